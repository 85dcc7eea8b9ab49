// Render passes, pipelines and command recording. Targets (offscreen, swapchain) and the frame
// loop's submit/present live in render_target.cpp.
#include "renderer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstring>

#include "ground_frag.h"
#include "ground_vert.h"
#include "image_frag.h"
#include "image_vert.h"
#include "line_frag.h"
#include "line_vert.h"
#include "scene_frag.h"
#include "scene_vert.h"
#include "shadow_vert.h"
#include "sky_frag.h"
#include "sky_vert.h"

namespace game {
namespace {

// Mirrors shaders/common.glsl (std140).
struct FrameUniforms {
  glm::mat4 view_proj;
  glm::mat4 inv_view_proj;
  glm::mat4 light_view_proj;
  glm::vec4 camera_pos;
  glm::vec4 light_dir;
  glm::vec4 light_color;
  glm::vec4 sky_zenith;
  glm::vec4 sky_horizon;
  glm::vec4 ground_bounce;
  glm::vec4 fog;
};

struct DrawPush {
  glm::mat4 model;
  glm::vec4 tint;
  uint32_t joint_base;
  uint32_t flags;
  float emissive;
  float pad;
};
static_assert(sizeof(DrawPush) == 96, "push constants must match shaders/common.glsl");

template <size_t N>
anima::Result<VkShaderModule> shader(VkDevice device, const uint32_t (&code)[N]) {
  VkShaderModuleCreateInfo ci{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
  ci.codeSize = N * sizeof(uint32_t);
  ci.pCode = code;
  VkShaderModule m;
  GAME_VK_TRY(vkCreateShaderModule(device, &ci, nullptr, &m));
  return m;
}

struct PipelineDesc {
  VkShaderModule vert = VK_NULL_HANDLE, frag = VK_NULL_HANDLE;
  std::vector<VkVertexInputAttributeDescription> attributes;
  uint32_t stride = 0;
  VkPrimitiveTopology topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
  bool depth_test = true, depth_write = true, blend = false, depth_bias = false;
  VkCullModeFlags cull = VK_CULL_MODE_BACK_BIT;
  VkRenderPass pass = VK_NULL_HANDLE;
  int32_t frag_constant0 = -1;  // >= 0: value of the fragment shader's constant_id 0
  VkCompareOp depth_op = VK_COMPARE_OP_LESS_OR_EQUAL;
};

anima::Result<VkPipeline> make_pipeline(VkDevice device, VkPipelineLayout layout,
                                        const PipelineDesc& d) {
  VkPipelineShaderStageCreateInfo stages[2]{};
  uint32_t stage_count = 0;
  for (auto [module, stage] : {std::pair{d.vert, VK_SHADER_STAGE_VERTEX_BIT},
                               std::pair{d.frag, VK_SHADER_STAGE_FRAGMENT_BIT}}) {
    if (!module) continue;
    VkPipelineShaderStageCreateInfo& s = stages[stage_count++];
    s.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
    s.stage = stage;
    s.module = module;
    s.pName = "main";
  }
  const VkSpecializationMapEntry spec_entry{0, 0, sizeof(int32_t)};
  const VkSpecializationInfo spec{1, &spec_entry, sizeof(int32_t), &d.frag_constant0};
  if (d.frag_constant0 >= 0 && d.frag) stages[stage_count - 1].pSpecializationInfo = &spec;
  VkVertexInputBindingDescription binding{0, d.stride, VK_VERTEX_INPUT_RATE_VERTEX};
  VkPipelineVertexInputStateCreateInfo vi{
      VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
  if (d.stride) {
    vi.vertexBindingDescriptionCount = 1;
    vi.pVertexBindingDescriptions = &binding;
    vi.vertexAttributeDescriptionCount = static_cast<uint32_t>(d.attributes.size());
    vi.pVertexAttributeDescriptions = d.attributes.data();
  }
  VkPipelineInputAssemblyStateCreateInfo ia{
      VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
  ia.topology = d.topology;
  VkPipelineViewportStateCreateInfo vp{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
  vp.viewportCount = 1;
  vp.scissorCount = 1;
  VkPipelineRasterizationStateCreateInfo rs{
      VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
  rs.polygonMode = VK_POLYGON_MODE_FILL;
  rs.cullMode = d.cull;
  rs.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
  rs.lineWidth = 1.0f;
  rs.depthBiasEnable = d.depth_bias;
  rs.depthBiasConstantFactor = 1.5f;
  rs.depthBiasSlopeFactor = 2.0f;
  VkPipelineMultisampleStateCreateInfo ms{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
  ms.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
  VkPipelineDepthStencilStateCreateInfo ds{
      VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
  ds.depthTestEnable = d.depth_test;
  ds.depthWriteEnable = d.depth_write;
  ds.depthCompareOp = d.depth_op;
  VkPipelineColorBlendAttachmentState att{};
  att.colorWriteMask = VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT |
                       VK_COLOR_COMPONENT_B_BIT | VK_COLOR_COMPONENT_A_BIT;
  if (d.blend) {
    att.blendEnable = VK_TRUE;
    att.srcColorBlendFactor = VK_BLEND_FACTOR_SRC_ALPHA;
    att.dstColorBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
    att.colorBlendOp = VK_BLEND_OP_ADD;
    att.srcAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
    att.dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
    att.alphaBlendOp = VK_BLEND_OP_ADD;
  }
  VkPipelineColorBlendStateCreateInfo cb{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
  cb.attachmentCount = d.frag ? 1 : 0;
  cb.pAttachments = &att;
  const VkDynamicState dyn_states[] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
  VkPipelineDynamicStateCreateInfo dyn{VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
  dyn.dynamicStateCount = 2;
  dyn.pDynamicStates = dyn_states;
  VkGraphicsPipelineCreateInfo ci{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO};
  ci.stageCount = stage_count;
  ci.pStages = stages;
  ci.pVertexInputState = &vi;
  ci.pInputAssemblyState = &ia;
  ci.pViewportState = &vp;
  ci.pRasterizationState = &rs;
  ci.pMultisampleState = &ms;
  ci.pDepthStencilState = &ds;
  ci.pColorBlendState = &cb;
  ci.pDynamicState = &dyn;
  ci.layout = layout;
  ci.renderPass = d.pass;
  VkPipeline p;
  GAME_VK_TRY(vkCreateGraphicsPipelines(device, VK_NULL_HANDLE, 1, &ci, nullptr, &p));
  return p;
}

// The six planes of a Vulkan clip volume (x, y in [-w, w], z in [0, w]) in world space, as
// (normal, offset) with inside >= 0; a sphere is outside when it lies wholly behind one plane.
struct Frustum {
  glm::vec4 planes[6];
  explicit Frustum(const glm::mat4& m) {
    auto row = [&](int i) { return glm::vec4(m[0][i], m[1][i], m[2][i], m[3][i]); };
    planes[0] = row(3) + row(0);
    planes[1] = row(3) - row(0);
    planes[2] = row(3) + row(1);
    planes[3] = row(3) - row(1);
    planes[4] = row(2);
    planes[5] = row(3) - row(2);
    for (glm::vec4& p : planes) p /= glm::length(glm::vec3(p));
  }
  bool visible(const glm::vec4& sphere) const {
    if (sphere.w <= 0.0f) return true;
    for (const glm::vec4& p : planes) {
      if (glm::dot(glm::vec3(p), glm::vec3(sphere)) + p.w < -sphere.w) return false;
    }
    return true;
  }
};

// Whether a caster's shadow can be seen: it is in the shadow map, and the volume its bounding
// sphere sweeps along the light down to the ground (everything its shadow can fall on) meets the
// view. Casters behind the camera, about half of the shadow map's area, are skipped this way.
bool shadow_visible(const DrawItem& d, const Frustum& camera, const Frustum& light,
                    const glm::vec3& to_sun) {
  if (!d.casts_shadow || !light.visible(d.bounds)) return false;
  if (d.bounds.w <= 0.0f || to_sun.y < 0.05f) return true;
  const glm::vec3 c(d.bounds);
  const glm::vec3 g = c - to_sun * (std::max(c.y, 0.0f) / to_sun.y);
  return camera.visible(glm::vec4(0.5f * (c + g), d.bounds.w + 0.5f * glm::length(c - g)));
}

// A light-space orthographic projection around `focus`, snapped to whole shadow texels so that
// the shadow edges do not crawl while the camera follows the character.
glm::mat4 light_matrix(const glm::vec3& focus, const glm::vec3& to_sun, float radius,
                       uint32_t size) {
  const glm::vec3 f = -glm::normalize(to_sun);
  const glm::vec3 up = std::fabs(f.y) > 0.99f ? glm::vec3(0, 0, 1) : glm::vec3(0, 1, 0);
  const glm::vec3 r = glm::normalize(glm::cross(f, up));
  const glm::vec3 u = glm::cross(r, f);
  const float texel = 2.0f * radius / static_cast<float>(size);
  glm::vec3 c(glm::dot(focus, r), glm::dot(focus, u), glm::dot(focus, f));
  c.x = std::floor(c.x / texel) * texel;
  c.y = std::floor(c.y / texel) * texel;
  glm::mat4 view(1.0f);
  view[0] = glm::vec4(r.x, u.x, -f.x, 0);
  view[1] = glm::vec4(r.y, u.y, -f.y, 0);
  view[2] = glm::vec4(r.z, u.z, -f.z, 0);
  view[3] = glm::vec4(-c.x, -c.y, c.z, 1);
  const float depth = 60.0f;
  return ortho_vk(-radius, radius, -radius, radius, -depth, depth) * view;
}

}  // namespace

glm::mat4 perspective_vk(float fov_y, float aspect, float n, float f) {
  const float t = 1.0f / std::tan(0.5f * fov_y);
  glm::mat4 m(0.0f);
  m[0][0] = t / aspect;
  m[1][1] = -t;  // Vulkan clip space has y pointing down
  m[2][2] = f / (n - f);
  m[2][3] = -1.0f;
  m[3][2] = n * f / (n - f);
  return m;
}

glm::mat4 ortho_vk(float l, float r, float b, float t, float n, float f) {
  glm::mat4 m(1.0f);
  m[0][0] = 2.0f / (r - l);
  m[1][1] = -2.0f / (t - b);
  m[2][2] = -1.0f / (f - n);
  m[3][0] = -(r + l) / (r - l);
  m[3][1] = (t + b) / (t - b);
  m[3][2] = -n / (f - n);
  return m;
}

anima::Result<void> Renderer::create_passes() {
  VkDevice dev = ctx_.device();
  // Shadow pass: depth only, left readable by the main pass's fragment shader.
  {
    VkAttachmentDescription a{};
    a.format = shadow_format_;
    a.samples = VK_SAMPLE_COUNT_1_BIT;
    a.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    a.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    a.stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
    a.stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    a.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    a.finalLayout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_READ_ONLY_OPTIMAL;
    VkAttachmentReference ref{0, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL};
    VkSubpassDescription sp{};
    sp.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
    sp.pDepthStencilAttachment = &ref;
    VkSubpassDependency deps[2]{};
    // The previous frame's main pass must finish sampling before this pass overwrites.
    deps[0] = {
        VK_SUBPASS_EXTERNAL,
        0,
        VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT,
        VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT,
        0,
        VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_READ_BIT,
        0};
    deps[1] = {0,
               VK_SUBPASS_EXTERNAL,
               VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT,
               VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT,
               VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT,
               VK_ACCESS_SHADER_READ_BIT,
               0};
    VkRenderPassCreateInfo ci{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
    ci.attachmentCount = 1;
    ci.pAttachments = &a;
    ci.subpassCount = 1;
    ci.pSubpasses = &sp;
    ci.dependencyCount = 2;
    ci.pDependencies = deps;
    GAME_VK_TRY(vkCreateRenderPass(dev, &ci, nullptr, &shadow_pass_));
  }
  // Main pass: colour + depth; the colour ends ready to present or to be copied out.
  {
    VkAttachmentDescription a[2]{};
    a[0].format = color_format_;
    a[0].samples = VK_SAMPLE_COUNT_1_BIT;
    a[0].loadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;  // geometry or the sky covers every pixel
    a[0].storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    a[0].stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
    a[0].stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    a[0].initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    a[0].finalLayout =
        headless() ? VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL : VK_IMAGE_LAYOUT_PRESENT_SRC_KHR;
    a[1] = a[0];
    a[1].format = depth_format_;
    a[1].loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    a[1].storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    a[1].finalLayout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;
    VkAttachmentReference color_ref{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
    VkAttachmentReference depth_ref{1, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL};
    VkSubpassDescription sp{};
    sp.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
    sp.colorAttachmentCount = 1;
    sp.pColorAttachments = &color_ref;
    sp.pDepthStencilAttachment = &depth_ref;
    VkSubpassDependency deps[2]{};
    const VkPipelineStageFlags fb_stages = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT |
                                           VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT |
                                           VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT;
    // Previous frame's writes (and the screenshot copy) before this frame's writes; the swapchain
    // acquire semaphore waits at COLOR_ATTACHMENT_OUTPUT, which this also orders the layout
    // transition after.
    deps[0] = {VK_SUBPASS_EXTERNAL,
               0,
               fb_stages | VK_PIPELINE_STAGE_TRANSFER_BIT,
               fb_stages,
               VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT,
               VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT |
                   VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_READ_BIT,
               0};
    deps[1] = {0,
               VK_SUBPASS_EXTERNAL,
               VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
               headless() ? VK_PIPELINE_STAGE_TRANSFER_BIT : VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT,
               VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT,
               headless() ? VkAccessFlags(VK_ACCESS_TRANSFER_READ_BIT) : VkAccessFlags(0),
               0};
    VkRenderPassCreateInfo ci{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
    ci.attachmentCount = 2;
    ci.pAttachments = a;
    ci.subpassCount = 1;
    ci.pSubpasses = &sp;
    ci.dependencyCount = 2;
    ci.pDependencies = deps;
    GAME_VK_TRY(vkCreateRenderPass(dev, &ci, nullptr, &main_pass_));
  }
  return {};
}

anima::Result<void> Renderer::create_pipelines() {
  VkDevice dev = ctx_.device();
  VkDescriptorSetLayoutBinding b[4]{};
  b[0] = {0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1,
          VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, nullptr};
  b[1] = {1, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_VERTEX_BIT, nullptr};
  b[2] = {2, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, VK_SHADER_STAGE_FRAGMENT_BIT, nullptr};
  b[3] = {3, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_FRAGMENT_BIT, nullptr};
  VkDescriptorSetLayoutCreateInfo lci{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  lci.bindingCount = 4;
  lci.pBindings = b;
  GAME_VK_TRY(vkCreateDescriptorSetLayout(dev, &lci, nullptr, &set_layout_));
  VkPushConstantRange push{VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0,
                           sizeof(DrawPush)};
  VkPipelineLayoutCreateInfo pci{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  pci.setLayoutCount = 1;
  pci.pSetLayouts = &set_layout_;
  pci.pushConstantRangeCount = 1;
  pci.pPushConstantRanges = &push;
  GAME_VK_TRY(vkCreatePipelineLayout(dev, &pci, nullptr, &layout_));

  auto scene_vs = shader(dev, k_scene_vert);
  auto scene_fs = shader(dev, k_scene_frag);
  auto ground_fs = shader(dev, k_ground_frag);
  auto ground_vs = shader(dev, k_ground_vert);
  auto shadow_vs = shader(dev, k_shadow_vert);
  auto sky_vs = shader(dev, k_sky_vert);
  auto sky_fs = shader(dev, k_sky_frag);
  auto line_vs = shader(dev, k_line_vert);
  auto line_fs = shader(dev, k_line_frag);
  auto image_vs = shader(dev, k_image_vert);
  auto image_fs = shader(dev, k_image_frag);
  for (auto* s : {&scene_vs, &scene_fs, &ground_vs, &ground_fs, &shadow_vs, &sky_vs, &sky_fs,
                  &line_vs, &line_fs, &image_vs, &image_fs}) {
    if (!*s) return s->error();
  }
  const std::vector<VkVertexInputAttributeDescription> full = {
      {0, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(Vertex, position)},
      {1, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(Vertex, normal)},
      {2, 0, VK_FORMAT_R8G8B8A8_UNORM, offsetof(Vertex, color)},
      {3, 0, VK_FORMAT_R16G16B16A16_UINT, offsetof(Vertex, joints)},
      {4, 0, VK_FORMAT_R32G32B32A32_SFLOAT, offsetof(Vertex, weights)}};

  PipelineDesc scene;
  scene.vert = *scene_vs;
  scene.frag = *scene_fs;
  scene.attributes = full;
  scene.stride = sizeof(Vertex);
  scene.pass = main_pass_;
  auto p = make_pipeline(dev, layout_, scene);
  if (!p) return p.error();
  scene_pipe_ = *p;
  // The ground: vertices from the index (ground.vert), the shadowed rectangles and the rest.
  PipelineDesc ground = scene;
  ground.vert = *ground_vs;
  ground.frag = *ground_fs;
  ground.attributes.clear();
  ground.stride = 0;
  ground.frag_constant0 = 1;
  p = make_pipeline(dev, layout_, ground);
  if (!p) return p.error();
  ground_pipe_ = *p;
  // The plane around the receivers: its depth pushed back and compared LESS, so that it loses
  // against every pixel they wrote (the same plane, same depth up to rounding).
  ground.frag_constant0 = 0;
  ground.depth_bias = true;
  ground.depth_op = VK_COMPARE_OP_LESS;
  p = make_pipeline(dev, layout_, ground);
  if (!p) return p.error();
  ground_lit_pipe_ = *p;

  PipelineDesc shadow = scene;
  shadow.vert = *shadow_vs;
  shadow.frag = VK_NULL_HANDLE;
  shadow.attributes = {full[0], full[3], full[4]};
  shadow.depth_bias = true;
  shadow.cull = VK_CULL_MODE_NONE;  // thin props (target discs) must cast from both sides
  shadow.pass = shadow_pass_;
  p = make_pipeline(dev, layout_, shadow);
  if (!p) return p.error();
  shadow_pipe_ = *p;

  PipelineDesc sky;
  sky.vert = *sky_vs;
  sky.frag = *sky_fs;
  sky.depth_write = false;  // depth test LESS_OR_EQUAL against the cleared 1.0
  sky.cull = VK_CULL_MODE_NONE;
  sky.pass = main_pass_;
  p = make_pipeline(dev, layout_, sky);
  if (!p) return p.error();
  sky_pipe_ = *p;

  PipelineDesc line;
  line.vert = *line_vs;
  line.frag = *line_fs;
  line.attributes = {{0, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(LineVertex, position)},
                     {1, 0, VK_FORMAT_R32G32B32A32_SFLOAT, offsetof(LineVertex, color)}};
  line.stride = sizeof(LineVertex);
  line.topology = VK_PRIMITIVE_TOPOLOGY_LINE_LIST;
  line.depth_test = line.depth_write = false;
  line.blend = true;
  line.cull = VK_CULL_MODE_NONE;
  line.pass = main_pass_;
  p = make_pipeline(dev, layout_, line);
  if (!p) return p.error();
  line_pipe_ = *p;

  PipelineDesc image;
  image.vert = *image_vs;
  image.frag = *image_fs;
  image.depth_test = image.depth_write = false;
  image.cull = VK_CULL_MODE_NONE;
  image.pass = main_pass_;
  image.frag_constant0 = 0;
  p = make_pipeline(dev, layout_, image);
  if (!p) return p.error();
  image_pipe_ = *p;
  image.frag_constant0 = 1;
  p = make_pipeline(dev, layout_, image);
  if (!p) return p.error();
  rect_pipe_ = *p;

  for (auto* s : {&scene_vs, &scene_fs, &ground_vs, &ground_fs, &shadow_vs, &sky_vs, &sky_fs,
                  &line_vs, &line_fs, &image_vs, &image_fs}) {
    vkDestroyShaderModule(dev, **s, nullptr);
  }
  return {};
}

anima::Result<void> Renderer::init(const RendererConfig& config) {
  config_ = config;
  config_.max_joints = std::max<uint32_t>(config_.max_joints, 1);
  VkDevice dev = ctx_.device();
  const VkFormatFeatureFlags sampled_depth =
      VK_FORMAT_FEATURE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_FORMAT_FEATURE_SAMPLED_IMAGE_BIT;
  bool linear_shadow = true;
  if (ctx_.format_supports(VK_FORMAT_D16_UNORM,
                           sampled_depth | VK_FORMAT_FEATURE_SAMPLED_IMAGE_FILTER_LINEAR_BIT)) {
    shadow_format_ = VK_FORMAT_D16_UNORM;
  } else if (ctx_.format_supports(VK_FORMAT_D32_SFLOAT, sampled_depth)) {
    shadow_format_ = VK_FORMAT_D32_SFLOAT;
    linear_shadow = ctx_.format_supports(VK_FORMAT_D32_SFLOAT,
                                         VK_FORMAT_FEATURE_SAMPLED_IMAGE_FILTER_LINEAR_BIT);
  } else {
    return anima::make_error("the Vulkan device cannot sample a depth image (shadow map)");
  }
  if (!ctx_.format_supports(depth_format_, VK_FORMAT_FEATURE_DEPTH_STENCIL_ATTACHMENT_BIT)) {
    depth_format_ = VK_FORMAT_D24_UNORM_S8_UINT;
  }
  if (auto r = create_target(config_.width, config_.height); !r) return r;
  if (auto r = create_passes(); !r) return r;
  if (auto r = create_pipelines(); !r) return r;
  if (auto r = create_framebuffers(); !r) return r;

  auto sm =
      ctx_.create_image(config_.shadow_size, config_.shadow_size, shadow_format_,
                        VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT,
                        VK_IMAGE_ASPECT_DEPTH_BIT);
  if (!sm) return sm.error();
  shadow_map_ = *sm;
  VkFramebufferCreateInfo fci{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
  fci.renderPass = shadow_pass_;
  fci.attachmentCount = 1;
  fci.pAttachments = &shadow_map_.view;
  fci.width = fci.height = config_.shadow_size;
  fci.layers = 1;
  GAME_VK_TRY(vkCreateFramebuffer(dev, &fci, nullptr, &shadow_fb_));
  VkSamplerCreateInfo sci{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
  sci.magFilter = sci.minFilter = linear_shadow ? VK_FILTER_LINEAR : VK_FILTER_NEAREST;
  // Outside the map: the white border, which compares as lit (shadow.glsl needs no bounds test).
  sci.addressModeU = sci.addressModeV = sci.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_BORDER;
  sci.compareEnable = VK_TRUE;
  sci.compareOp = VK_COMPARE_OP_LESS_OR_EQUAL;
  sci.maxLod = 0.0f;
  sci.borderColor = VK_BORDER_COLOR_FLOAT_OPAQUE_WHITE;
  GAME_VK_TRY(vkCreateSampler(dev, &sci, nullptr, &shadow_sampler_));
  linear_shadow_ = linear_shadow;

  VkDescriptorPoolSize sizes[3] = {{VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, kFramesInFlight},
                                   {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 2 * kFramesInFlight},
                                   {VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, kFramesInFlight}};
  VkDescriptorPoolCreateInfo dpci{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  dpci.maxSets = kFramesInFlight;
  dpci.poolSizeCount = 3;
  dpci.pPoolSizes = sizes;
  GAME_VK_TRY(vkCreateDescriptorPool(dev, &dpci, nullptr, &pool_));

  for (Slot& s : slots_) {
    VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    ai.commandPool = ctx_.command_pool();
    ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    ai.commandBufferCount = 1;
    GAME_VK_TRY(vkAllocateCommandBuffers(dev, &ai, &s.cmd));
    VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    fi.flags = VK_FENCE_CREATE_SIGNALED_BIT;
    GAME_VK_TRY(vkCreateFence(dev, &fi, nullptr, &s.fence));
    VkSemaphoreCreateInfo si{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
    GAME_VK_TRY(vkCreateSemaphore(dev, &si, nullptr, &s.acquired));
    auto u = ctx_.create_buffer(sizeof(FrameUniforms), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, true);
    auto j = ctx_.create_buffer(sizeof(glm::mat4) * config_.max_joints,
                                VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, true);
    auto l = ctx_.create_buffer(sizeof(LineVertex) * std::max<uint32_t>(config_.max_lines, 2),
                                VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, true);
    if (!u) return u.error();
    if (!j) return j.error();
    if (!l) return l.error();
    auto im = ctx_.create_buffer(sizeof(uint32_t) * std::max<uint32_t>(config_.max_image_pixels, 1),
                                 VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, true);
    if (!im) return im.error();
    s.image = *im;
    s.uniforms = *u;
    s.joints = *j;
    s.lines = *l;
    static_cast<glm::mat4*>(s.joints.mapped)[0] = glm::mat4(1.0f);
    VkDescriptorSetAllocateInfo dai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    dai.descriptorPool = pool_;
    dai.descriptorSetCount = 1;
    dai.pSetLayouts = &set_layout_;
    GAME_VK_TRY(vkAllocateDescriptorSets(dev, &dai, &s.set));
    VkDescriptorBufferInfo ub{s.uniforms.buffer, 0, VK_WHOLE_SIZE};
    VkDescriptorBufferInfo jb{s.joints.buffer, 0, VK_WHOLE_SIZE};
    VkDescriptorImageInfo ii{shadow_sampler_, shadow_map_.view,
                             VK_IMAGE_LAYOUT_DEPTH_STENCIL_READ_ONLY_OPTIMAL};
    VkDescriptorBufferInfo ib{s.image.buffer, 0, VK_WHOLE_SIZE};
    VkWriteDescriptorSet w[4]{};
    for (int i = 0; i < 4; ++i) {
      w[i].sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET;
      w[i].dstSet = s.set;
      w[i].dstBinding = static_cast<uint32_t>(i);
      w[i].descriptorCount = 1;
      w[i].descriptorType = i == 0   ? VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER
                            : i == 2 ? VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER
                                     : VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    }
    w[0].pBufferInfo = &ub;
    w[1].pBufferInfo = &jb;
    w[2].pImageInfo = &ii;
    w[3].pBufferInfo = &ib;
    vkUpdateDescriptorSets(dev, 4, w, 0, nullptr);
  }
  return {};
}

anima::Result<std::unique_ptr<Renderer>> Renderer::create(VulkanContext& ctx,
                                                          const RendererConfig& config) {
  std::unique_ptr<Renderer> r(new Renderer(ctx));
  if (auto ok = r->init(config); !ok) return ok.error();
  return r;
}

Renderer::~Renderer() {
  VkDevice dev = ctx_.device();
  vkDeviceWaitIdle(dev);
  destroy_target();
  for (GpuMesh& m : meshes_) {
    ctx_.destroy(m.vertices);
    ctx_.destroy(m.indices);
  }
  for (Slot& s : slots_) {
    ctx_.destroy(s.uniforms);
    ctx_.destroy(s.joints);
    ctx_.destroy(s.lines);
    ctx_.destroy(s.image);
    if (s.fence) vkDestroyFence(dev, s.fence, nullptr);
    if (s.acquired) vkDestroySemaphore(dev, s.acquired, nullptr);
  }
  if (pool_) vkDestroyDescriptorPool(dev, pool_, nullptr);
  if (shadow_sampler_) vkDestroySampler(dev, shadow_sampler_, nullptr);
  if (shadow_fb_) vkDestroyFramebuffer(dev, shadow_fb_, nullptr);
  ctx_.destroy(shadow_map_);
  for (VkPipeline p : {scene_pipe_, ground_pipe_, ground_lit_pipe_, shadow_pipe_, sky_pipe_,
                       line_pipe_, image_pipe_, rect_pipe_}) {
    if (p) vkDestroyPipeline(dev, p, nullptr);
  }
  if (layout_) vkDestroyPipelineLayout(dev, layout_, nullptr);
  if (set_layout_) vkDestroyDescriptorSetLayout(dev, set_layout_, nullptr);
  if (main_pass_) vkDestroyRenderPass(dev, main_pass_, nullptr);
  if (shadow_pass_) vkDestroyRenderPass(dev, shadow_pass_, nullptr);
}

anima::Result<uint32_t> Renderer::add_mesh(const MeshData& mesh) {
  if (mesh.vertices.empty() || mesh.indices.empty()) {
    return anima::make_error("renderer: empty mesh");
  }
  GpuMesh g;
  auto vb = ctx_.upload_buffer(mesh.vertices.data(), mesh.vertices.size() * sizeof(Vertex),
                               VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
  if (!vb) return vb.error();
  auto ib = ctx_.upload_buffer(mesh.indices.data(), mesh.indices.size() * sizeof(uint32_t),
                               VK_BUFFER_USAGE_INDEX_BUFFER_BIT);
  if (!ib) return ib.error();
  g.vertices = *vb;
  g.indices = *ib;
  g.index_count = static_cast<uint32_t>(mesh.indices.size());
  g.lo = glm::vec3(1e30f), g.hi = glm::vec3(-1e30f);
  for (const Vertex& v : mesh.vertices)
    g.lo = glm::min(g.lo, v.position), g.hi = glm::max(g.hi, v.position);
  meshes_.push_back(g);
  return static_cast<uint32_t>(meshes_.size() - 1);
}

std::span<uint32_t> Renderer::image_pixels() {
  return {static_cast<uint32_t*>(slots_[slot_].image.mapped), config_.max_image_pixels};
}

void Renderer::draw_image(VkCommandBuffer cmd, int x, int y, int width, int height) {
  if (uint64_t(std::max(width, 0)) * uint64_t(std::max(height, 0)) > config_.max_image_pixels)
    return;
  draw_screen_rect(cmd, image_pipe_, x, y, width, height, glm::vec4(0.0f));
}

void Renderer::draw_rect(VkCommandBuffer cmd, int x, int y, int width, int height,
                         const glm::vec4& colour) {
  draw_screen_rect(cmd, rect_pipe_, x, y, width, height, colour);
}

void Renderer::draw_screen_rect(VkCommandBuffer cmd, VkPipeline pipe, int x, int y, int width,
                                int height, const glm::vec4& colour) {
  const int x0 = std::max(x, 0), y0 = std::max(y, 0);
  const int x1 = std::min(x + width, int(extent_.width)),
            y1 = std::min(y + height, int(extent_.height));
  if (width <= 0 || height <= 0 || x1 <= x0 || y1 <= y0) return;
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipe);
  vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, layout_, 0, 1, &slots_[slot_].set,
                          0, nullptr);
  const VkViewport vp{0, 0, float(extent_.width), float(extent_.height), 0.0f, 1.0f};
  const VkRect2D sc{{x0, y0}, {uint32_t(x1 - x0), uint32_t(y1 - y0)}};
  vkCmdSetViewport(cmd, 0, 1, &vp);
  vkCmdSetScissor(cmd, 0, 1, &sc);
  DrawPush p{glm::mat4(0.0f), colour, 0, 0, 0.0f, 0.0f};
  p.model[0] = glm::vec4(float(x), float(y), float(width), float(height));
  p.model[1] = glm::vec4(float(extent_.width), float(extent_.height), 0.0f, 0.0f);
  vkCmdPushConstants(cmd, layout_, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0,
                     sizeof(p), &p);
  vkCmdDraw(cmd, 6, 1, 0, 0);
}

std::span<glm::mat4> Renderer::joints() {
  return {static_cast<glm::mat4*>(slots_[slot_].joints.mapped), config_.max_joints};
}

void Renderer::write_uniforms(const FrameData& frame, uint32_t slot) {
  const Lighting& L = frame.lighting;
  FrameUniforms u;
  u.view_proj = frame.view.proj * frame.view.view;
  u.inv_view_proj = glm::inverse(u.view_proj);
  u.light_view_proj =
      light_matrix(frame.view.focus, L.sun_direction, L.shadow_radius, config_.shadow_size);
  light_view_proj_ = u.light_view_proj;
  u.camera_pos = glm::vec4(frame.view.eye, frame.view.time);
  u.light_dir = glm::vec4(glm::normalize(L.sun_direction), 1.0f / config_.shadow_size);
  u.light_color = glm::vec4(L.sun_color, 0.0f);
  u.sky_zenith = glm::vec4(L.sky_zenith, 0.0f);
  u.sky_horizon = glm::vec4(L.sky_horizon, 0.0f);
  u.ground_bounce = glm::vec4(L.ground_bounce, 0.0f);
  u.fog = glm::vec4(L.fog_density, float(config_.shadow_size), L.exposure, L.shadow_radius);
  std::memcpy(slots_[slot].uniforms.mapped, &u, sizeof(u));
}

// The ground plane: first, with the shadowed pipeline, the rectangles where a caster's shadow
// can fall (each caster's bounding cube swept along the light onto y = 0, clipped to the shadow
// map's footprint); then the whole plane with the unshadowed pipeline, whose depth is biased
// away from the camera and compared LESS, so it fails on every pixel a rectangle wrote. The
// shadow lookup is most of the ground's cost on a CPU rasterizer, and the rectangles cover a
// small part of the screen; they are made disjoint (RectCover) so that none is shaded twice. The
// casters are those the shadow pass drew (casters_). A skinned caster without bounds, or more
// than RectCover::kMaxInput casters, shadow the whole footprint.
void Renderer::draw_ground(VkCommandBuffer cmd, const DrawItem& d, const FrameData& frame,
                           const glm::vec3& to_sun) {
  const float h = kGroundHalfSize;
  // The light's clip box is an orthographic prism: its four edges along the light direction
  // meet the plane y = 0 at the corners of the footprint, a parallelogram; its bounding box in
  // x/z, one texel wider, is the most the shadow map can darken.
  const glm::mat4 inv = glm::inverse(light_view_proj_);
  glm::vec2 lo(h), hi(-h);
  for (float x : {-1.0f, 1.0f}) {
    for (float y : {-1.0f, 1.0f}) {
      glm::vec4 a = inv * glm::vec4(x, y, 0.0f, 1.0f), b = inv * glm::vec4(x, y, 1.0f, 1.0f);
      const glm::vec3 p = glm::vec3(a) / a.w, q = glm::vec3(b) / b.w;
      const float dy = p.y - q.y;
      const float t = std::fabs(dy) > 1e-6f ? std::clamp(p.y / dy, 0.0f, 1.0f) : 0.5f;
      const glm::vec3 g = p + (q - p) * t;
      lo = glm::min(lo, glm::vec2(g.x, g.z));
      hi = glm::max(hi, glm::vec2(g.x, g.z));
    }
  }
  const glm::vec4 footprint(glm::max(lo - 0.1f, glm::vec2(-h)), glm::min(hi + 0.1f, glm::vec2(h)));

  std::array<glm::vec4, RectCover::kMaxInput> shadows;
  uint32_t n = 0;
  // A sun at the horizon: shadows reach anywhere.
  bool whole = casters_overflow_ || to_sun.y < 0.05f;
  // PCF reach and the normal offset: a few shadow texels.
  const float margin = 4.0f * 2.0f * frame.lighting.shadow_radius / float(config_.shadow_size);
  // The casters the shadow pass drew, and only those.
  for (uint32_t i = 0; i < caster_count_ && !whole; ++i) {
    const DrawItem& c = frame.draws[casters_[i]];
    if (c.mesh >= meshes_.size()) continue;
    glm::vec2 box_lo, box_hi;
    float top;
    if (c.flags & kDrawSkinned) {
      // Skinned vertices go where the joints put them: the draw's bounding sphere.
      if (c.bounds.w <= 0.0f) {
        whole = true;
        break;
      }
      box_lo = glm::vec2(c.bounds.x, c.bounds.z) - c.bounds.w;
      box_hi = glm::vec2(c.bounds.x, c.bounds.z) + c.bounds.w;
      top = c.bounds.y + c.bounds.w;
    } else {
      // A rigid mesh: the corners of its box placed by the model matrix.
      const GpuMesh& m = meshes_[c.mesh];
      box_lo = glm::vec2(1e30f), box_hi = glm::vec2(-1e30f), top = -1e30f;
      for (int k = 0; k < 8; ++k) {
        const glm::vec3 corner((k & 1) ? m.hi.x : m.lo.x, (k & 2) ? m.hi.y : m.lo.y,
                               (k & 4) ? m.hi.z : m.lo.z);
        const glm::vec3 w = glm::vec3(c.model * glm::vec4(corner, 1.0f));
        box_lo = glm::min(box_lo, glm::vec2(w.x, w.z));
        box_hi = glm::max(box_hi, glm::vec2(w.x, w.z));
        top = std::max(top, w.y);
      }
    }
    const glm::vec4 q = shadow_on_ground(box_lo - margin, box_hi + margin, top, to_sun);
    shadows[n++] = glm::vec4(glm::max(glm::vec2(q), glm::vec2(footprint)),
                             glm::min(glm::vec2(q.z, q.w), glm::vec2(footprint.z, footprint.w)));
  }
  std::array<glm::vec4, 2 * RectCover::kMaxInput> rects;
  int count = whole ? -1 : cover_.cover(std::span(shadows.data(), n), rects);
  if (count < 0) rects[0] = footprint, count = 1;
  receivers_ = uint32_t(count);

  DrawPush p{glm::mat4(0.0f), d.tint, 0, d.flags, d.emissive, 0.0f};
  auto rect = [&](const glm::vec4& r) {
    p.model[0] = r;
    vkCmdPushConstants(cmd, layout_, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0,
                       sizeof(p), &p);
    vkCmdDraw(cmd, 6, 1, 0, 0);
  };
  if (count > 0) {
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, ground_pipe_);
    for (int i = 0; i < count; ++i) rect(rects[size_t(i)]);
  }
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, ground_lit_pipe_);
  rect(glm::vec4(-h, -h, h, h));
}

void Renderer::record(VkCommandBuffer cmd, const FrameData& frame, Overlay* overlay, bool capture) {
  Slot& s = slots_[slot_];
  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  vkBeginCommandBuffer(cmd, &bi);
  vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, layout_, 0, 1, &s.set, 0, nullptr);

  const Frustum camera(frame.view.proj * frame.view.view), light(light_view_proj_);
  const glm::vec3 to_sun = glm::normalize(frame.lighting.sun_direction);
  auto draw_items = [&](bool shadow) {
    VkBuffer bound = VK_NULL_HANDLE;
    VkPipeline pipe = shadow ? shadow_pipe_ : scene_pipe_;
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipe);
    uint32_t& drawn = shadow ? drawn_shadow_ : drawn_main_;
    drawn = 0;
    if (shadow) caster_count_ = 0, casters_overflow_ = false;
    for (const DrawItem& d : frame.draws) {
      const uint32_t mesh = shadow && d.shadow_mesh < meshes_.size() ? d.shadow_mesh : d.mesh;
      if (mesh >= meshes_.size()) continue;
      if (shadow ? !shadow_visible(d, camera, light, to_sun) : !camera.visible(d.bounds)) continue;
      ++drawn;
      if (shadow) {
        // Remembered for the ground's shadow receivers (draw_ground, in the main pass).
        if (caster_count_ < casters_.size()) {
          casters_[caster_count_++] = uint32_t(&d - frame.draws.data());
        } else {
          casters_overflow_ = true;
        }
      }
      if (!shadow && (d.flags & kDrawGround)) {
        draw_ground(cmd, d, frame, to_sun);
        pipe = ground_lit_pipe_;
        continue;
      }
      if (!shadow) {
        if (pipe != scene_pipe_)
          vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipe = scene_pipe_);
      }
      const GpuMesh& m = meshes_[mesh];
      if (bound != m.vertices.buffer) {
        const VkDeviceSize offset = 0;
        vkCmdBindVertexBuffers(cmd, 0, 1, &m.vertices.buffer, &offset);
        vkCmdBindIndexBuffer(cmd, m.indices.buffer, 0, VK_INDEX_TYPE_UINT32);
        bound = m.vertices.buffer;
      }
      DrawPush p{d.model, d.tint, d.joint_base, d.flags, d.emissive, 0.0f};
      vkCmdPushConstants(cmd, layout_, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0,
                         sizeof(p), &p);
      vkCmdDrawIndexed(cmd, m.index_count, 1, 0, 0, 0);
    }
  };

  // Shadow pass.
  {
    VkClearValue clear{};
    clear.depthStencil = {1.0f, 0};
    VkRenderPassBeginInfo rp{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
    rp.renderPass = shadow_pass_;
    rp.framebuffer = shadow_fb_;
    rp.renderArea.extent = {config_.shadow_size, config_.shadow_size};
    rp.clearValueCount = 1;
    rp.pClearValues = &clear;
    vkCmdBeginRenderPass(cmd, &rp, VK_SUBPASS_CONTENTS_INLINE);
    VkViewport vp{0, 0, float(config_.shadow_size), float(config_.shadow_size), 0.0f, 1.0f};
    VkRect2D sc{{0, 0}, {config_.shadow_size, config_.shadow_size}};
    vkCmdSetViewport(cmd, 0, 1, &vp);
    vkCmdSetScissor(cmd, 0, 1, &sc);
    draw_items(true);
    vkCmdEndRenderPass(cmd);
  }
  // Main pass.
  {
    VkClearValue clear[2]{};
    clear[1].depthStencil = {1.0f, 0};
    VkRenderPassBeginInfo rp{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
    rp.renderPass = main_pass_;
    rp.framebuffer = framebuffers_[headless() ? 0 : image_index_];
    rp.renderArea.extent = extent_;
    rp.clearValueCount = 2;
    rp.pClearValues = clear;
    vkCmdBeginRenderPass(cmd, &rp, VK_SUBPASS_CONTENTS_INLINE);
    VkViewport vp{0, 0, float(extent_.width), float(extent_.height), 0.0f, 1.0f};
    VkRect2D sc{{0, 0}, extent_};
    vkCmdSetViewport(cmd, 0, 1, &vp);
    vkCmdSetScissor(cmd, 0, 1, &sc);
    draw_items(false);
    // The sky last: the depth test leaves it only the pixels no geometry covered.
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, sky_pipe_);
    {
      // The horizon's NDC y: where the horizontal direction the camera faces projects (a point
      // at infinity). Looking straight up or down it is off the screen below or above.
      const glm::vec3 forward =
          -glm::vec3(frame.view.view[0][2], frame.view.view[1][2], frame.view.view[2][2]);
      const glm::vec2 flat(forward.x, forward.z);
      float horizon = forward.y > 0.0f ? 10.0f : -10.0f;
      if (glm::length(flat) > 1e-3f) {
        const glm::vec4 c =
            frame.view.proj * frame.view.view * glm::vec4(flat.x, 0.0f, flat.y, 0.0f);
        if (c.w > 1e-6f) horizon = std::clamp(c.y / c.w, -10.0f, 10.0f);
      }
      DrawPush p{glm::mat4(0.0f), glm::vec4(0.0f), 0, 0, 0.0f, 0.0f};
      p.model[0].x = horizon;
      vkCmdPushConstants(cmd, layout_, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0,
                         sizeof(p), &p);
      vkCmdDraw(cmd, 11 * 4 * 6, 1, 0, 0);  // sky.vert: 11 bands of 4 cells
    }
    const uint32_t max_lines = std::max<uint32_t>(config_.max_lines, 2) & ~1u;
    const uint32_t n =
        std::min<uint32_t>(static_cast<uint32_t>(frame.lines.size()) & ~1u, max_lines);
    dropped_lines_ = static_cast<uint32_t>(frame.lines.size()) - n;
    if (n > 0) {
      std::memcpy(s.lines.mapped, frame.lines.data(), n * sizeof(LineVertex));
      vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, line_pipe_);
      const VkDeviceSize offset = 0;
      vkCmdBindVertexBuffers(cmd, 0, 1, &s.lines.buffer, &offset);
      vkCmdDraw(cmd, n, 1, 0, 0);
    }
    if (overlay) overlay->draw(cmd);
    vkCmdEndRenderPass(cmd);
  }
  if (capture && headless()) {
    VkBufferImageCopy copy{};
    copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    copy.imageExtent = {extent_.width, extent_.height, 1};
    vkCmdCopyImageToBuffer(cmd, offscreen_.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                           readback_[slot_].buffer, 1, &copy);
    VkBufferMemoryBarrier bb{VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER};
    bb.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    bb.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
    bb.srcQueueFamilyIndex = bb.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    bb.buffer = readback_[slot_].buffer;
    bb.size = VK_WHOLE_SIZE;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 0,
                         nullptr, 1, &bb, 0, nullptr);
    captured_ = true;
    captured_slot_ = slot_;
  }
  slot_captured_[slot_] = capture && headless();
  vkEndCommandBuffer(cmd);
}

}  // namespace game
