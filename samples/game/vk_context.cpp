#include "vk_context.h"

#include <cstdio>
#include <cstring>

#if defined(__SANITIZE_ADDRESS__)
#define GAME_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define GAME_ASAN 1
#endif
#endif
#ifdef GAME_ASAN
#include <dlfcn.h>
#include <link.h>
#endif

namespace game {

const char* vk_result_name(VkResult r) {
  switch (r) {
#define GAME_CASE(x) \
  case x:            \
    return #x;
    GAME_CASE(VK_SUCCESS)
    GAME_CASE(VK_NOT_READY)
    GAME_CASE(VK_TIMEOUT)
    GAME_CASE(VK_INCOMPLETE)
    GAME_CASE(VK_SUBOPTIMAL_KHR)
    GAME_CASE(VK_ERROR_OUT_OF_HOST_MEMORY)
    GAME_CASE(VK_ERROR_OUT_OF_DEVICE_MEMORY)
    GAME_CASE(VK_ERROR_INITIALIZATION_FAILED)
    GAME_CASE(VK_ERROR_DEVICE_LOST)
    GAME_CASE(VK_ERROR_MEMORY_MAP_FAILED)
    GAME_CASE(VK_ERROR_LAYER_NOT_PRESENT)
    GAME_CASE(VK_ERROR_EXTENSION_NOT_PRESENT)
    GAME_CASE(VK_ERROR_FEATURE_NOT_PRESENT)
    GAME_CASE(VK_ERROR_INCOMPATIBLE_DRIVER)
    GAME_CASE(VK_ERROR_TOO_MANY_OBJECTS)
    GAME_CASE(VK_ERROR_FORMAT_NOT_SUPPORTED)
    GAME_CASE(VK_ERROR_SURFACE_LOST_KHR)
    GAME_CASE(VK_ERROR_NATIVE_WINDOW_IN_USE_KHR)
    GAME_CASE(VK_ERROR_OUT_OF_DATE_KHR)
#undef GAME_CASE
    default:
      return "VkResult error";
  }
}

namespace {

// Sanitizer builds only: the loader unloads the driver and layers at vkDestroyInstance, and
// LeakSanitizer then reports the driver's global allocations (now referenced from unmapped
// memory) as leaks of unknown modules. Keeping those modules mapped leaves only this program's
// own leaks in the report.
void pin_vulkan_modules() {
#ifdef GAME_ASAN
  dl_iterate_phdr(
      [](dl_phdr_info* info, size_t, void*) -> int {
        const char* name = info->dlpi_name;
        if (name && (std::strstr(name, "libvulkan_") || std::strstr(name, "libVkLayer_")))
          dlopen(name, RTLD_NOW | RTLD_NOLOAD | RTLD_NODELETE);
        return 0;
      },
      nullptr);
#endif
}

VKAPI_ATTR VkBool32 VKAPI_CALL on_debug(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                        VkDebugUtilsMessageTypeFlagsEXT,
                                        const VkDebugUtilsMessengerCallbackDataEXT* data,
                                        void* user) {
  auto* counts = static_cast<ValidationCounts*>(user);
  const char* what = nullptr;
  if (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) {
    what = "error";
    counts->errors++;
  } else if (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT) {
    what = "warning";
    counts->warnings++;
  }
  // Print the first few only: a broken frame loop would repeat the same message every frame.
  if (what && counts->errors + counts->warnings <= 20) {
    std::fprintf(stderr, "vulkan validation %s: %s\n", what, data->pMessage);
  }
  return VK_FALSE;
}

bool has_layer(const char* name) {
  uint32_t n = 0;
  vkEnumerateInstanceLayerProperties(&n, nullptr);
  std::vector<VkLayerProperties> layers(n);
  vkEnumerateInstanceLayerProperties(&n, layers.data());
  for (const auto& l : layers) {
    if (std::strcmp(l.layerName, name) == 0) return true;
  }
  return false;
}

int device_rank(VkPhysicalDeviceType t) {
  switch (t) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU:
      return 4;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU:
      return 3;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU:
      return 2;
    case VK_PHYSICAL_DEVICE_TYPE_CPU:
      return 1;
    default:
      return 0;
  }
}

}  // namespace

anima::Result<std::unique_ptr<VulkanContext>> VulkanContext::create(const ContextOptions& o) {
  std::unique_ptr<VulkanContext> ctx(new VulkanContext());
  ctx->validation_ = o.validation;

  uint32_t api = 0;
  if (vkEnumerateInstanceVersion(&api) != VK_SUCCESS || api < VK_API_VERSION_1_2) {
    return anima::make_error("no Vulkan 1.2 loader found (install libvulkan1 and a driver)");
  }
  std::vector<const char*> extensions = o.instance_extensions;
  std::vector<const char*> layers;
  if (o.validation) {
    if (!has_layer("VK_LAYER_KHRONOS_validation")) {
      return anima::make_error(
          "--validate needs VK_LAYER_KHRONOS_validation (Debian: vulkan-validationlayers)");
    }
    layers.push_back("VK_LAYER_KHRONOS_validation");
    extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  }
  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
  app.pApplicationName = "anima-game";
  app.pEngineName = "anima";
  app.apiVersion = VK_API_VERSION_1_2;
  VkDebugUtilsMessengerCreateInfoEXT dbg{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
  dbg.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                        VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  dbg.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                    VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                    VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
  dbg.pfnUserCallback = on_debug;
  dbg.pUserData = &ctx->counts_;
  VkInstanceCreateInfo ici{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  ici.pApplicationInfo = &app;
  ici.enabledExtensionCount = static_cast<uint32_t>(extensions.size());
  ici.ppEnabledExtensionNames = extensions.data();
  ici.enabledLayerCount = static_cast<uint32_t>(layers.size());
  ici.ppEnabledLayerNames = layers.data();
  if (o.validation) ici.pNext = &dbg;  // also reports problems in vkCreateInstance itself
  if (const VkResult r = vkCreateInstance(&ici, nullptr, &ctx->instance_); r != VK_SUCCESS) {
    return anima::make_error(
        r == VK_ERROR_INCOMPATIBLE_DRIVER
            ? std::string("no Vulkan driver found (install mesa-vulkan-drivers or a GPU driver)")
            : std::string("Vulkan: vkCreateInstance failed: ") + vk_result_name(r));
  }
  if (o.validation) {
    auto fn = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(ctx->instance_, "vkCreateDebugUtilsMessengerEXT"));
    if (fn) GAME_VK_TRY(fn(ctx->instance_, &dbg, nullptr, &ctx->messenger_));
  }
  if (o.make_surface) GAME_VK_TRY(o.make_surface(ctx->instance_, &ctx->surface_));

  uint32_t count = 0;
  vkEnumeratePhysicalDevices(ctx->instance_, &count, nullptr);
  std::vector<VkPhysicalDevice> devices(count);
  vkEnumeratePhysicalDevices(ctx->instance_, &count, devices.data());
  pin_vulkan_modules();
  int best_rank = -1;
  std::string names;
  for (VkPhysicalDevice d : devices) {
    VkPhysicalDeviceProperties p;
    vkGetPhysicalDeviceProperties(d, &p);
    names += std::string(names.empty() ? "" : ", ") + p.deviceName;
    if (p.apiVersion < VK_API_VERSION_1_2) continue;
    if (!o.gpu.empty() && std::string(p.deviceName).find(o.gpu) == std::string::npos) continue;
    uint32_t qn = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(d, &qn, nullptr);
    std::vector<VkQueueFamilyProperties> qs(qn);
    vkGetPhysicalDeviceQueueFamilyProperties(d, &qn, qs.data());
    for (uint32_t q = 0; q < qn; ++q) {
      if (!(qs[q].queueFlags & VK_QUEUE_GRAPHICS_BIT)) continue;
      if (ctx->surface_) {
        VkBool32 present = VK_FALSE;
        vkGetPhysicalDeviceSurfaceSupportKHR(d, q, ctx->surface_, &present);
        if (!present) continue;
      }
      const int rank = device_rank(p.deviceType);
      if (rank > best_rank) {
        best_rank = rank;
        ctx->physical_ = d;
        ctx->family_ = q;
      }
      break;
    }
  }
  if (!ctx->physical_) {
    if (devices.empty()) return anima::make_error("no Vulkan device found");
    return anima::make_error("no Vulkan 1.2 device with a graphics queue" +
                             std::string(ctx->surface_ ? " that can present to the window" : "") +
                             (o.gpu.empty() ? "" : " matching '" + o.gpu + "'") +
                             " (found: " + names + ")");
  }
  vkGetPhysicalDeviceProperties(ctx->physical_, &ctx->props_);
  vkGetPhysicalDeviceMemoryProperties(ctx->physical_, &ctx->mem_);

  const float priority = 1.0f;
  VkDeviceQueueCreateInfo qci{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
  qci.queueFamilyIndex = ctx->family_;
  qci.queueCount = 1;
  qci.pQueuePriorities = &priority;
  std::vector<const char*> dev_ext;
  if (ctx->surface_) dev_ext.push_back(VK_KHR_SWAPCHAIN_EXTENSION_NAME);
  VkDeviceCreateInfo dci{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
  dci.queueCreateInfoCount = 1;
  dci.pQueueCreateInfos = &qci;
  dci.enabledExtensionCount = static_cast<uint32_t>(dev_ext.size());
  dci.ppEnabledExtensionNames = dev_ext.data();
  GAME_VK_TRY(vkCreateDevice(ctx->physical_, &dci, nullptr, &ctx->device_));
  vkGetDeviceQueue(ctx->device_, ctx->family_, 0, &ctx->queue_);

  VkCommandPoolCreateInfo pci{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  pci.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  pci.queueFamilyIndex = ctx->family_;
  GAME_VK_TRY(vkCreateCommandPool(ctx->device_, &pci, nullptr, &ctx->pool_));
  return ctx;
}

VulkanContext::~VulkanContext() {
  if (device_) {
    vkDeviceWaitIdle(device_);
    vkDestroyCommandPool(device_, pool_, nullptr);
    vkDestroyDevice(device_, nullptr);
  }
  if (surface_) vkDestroySurfaceKHR(instance_, surface_, nullptr);
  if (messenger_) {
    auto fn = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
    if (fn) fn(instance_, messenger_, nullptr);
  }
  if (instance_) vkDestroyInstance(instance_, nullptr);
}

anima::Result<uint32_t> VulkanContext::memory_type(uint32_t bits,
                                                   VkMemoryPropertyFlags flags) const {
  for (uint32_t i = 0; i < mem_.memoryTypeCount; ++i) {
    if ((bits & (1u << i)) && (mem_.memoryTypes[i].propertyFlags & flags) == flags) return i;
  }
  return anima::make_error("no Vulkan memory type with the required properties");
}

bool VulkanContext::format_supports(VkFormat format, VkFormatFeatureFlags features) const {
  VkFormatProperties p;
  vkGetPhysicalDeviceFormatProperties(physical_, format, &p);
  return (p.optimalTilingFeatures & features) == features;
}

anima::Result<Buffer> VulkanContext::create_buffer(VkDeviceSize size, VkBufferUsageFlags usage,
                                                   bool host_visible) {
  Buffer b;
  b.size = size;
  VkBufferCreateInfo bci{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  bci.size = size;
  bci.usage = usage;
  bci.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  GAME_VK_TRY(vkCreateBuffer(device_, &bci, nullptr, &b.buffer));
  VkMemoryRequirements req;
  vkGetBufferMemoryRequirements(device_, b.buffer, &req);
  const VkMemoryPropertyFlags flags =
      host_visible ? VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT
                   : VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT;
  auto type = memory_type(req.memoryTypeBits, flags);
  if (!type) {
    destroy(b);
    return type.error();
  }
  VkMemoryAllocateInfo mai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  mai.allocationSize = req.size;
  mai.memoryTypeIndex = *type;
  GAME_VK_TRY(vkAllocateMemory(device_, &mai, nullptr, &b.memory));
  GAME_VK_TRY(vkBindBufferMemory(device_, b.buffer, b.memory, 0));
  if (host_visible) GAME_VK_TRY(vkMapMemory(device_, b.memory, 0, VK_WHOLE_SIZE, 0, &b.mapped));
  return b;
}

void VulkanContext::destroy(Buffer& b) {
  if (b.buffer) vkDestroyBuffer(device_, b.buffer, nullptr);
  if (b.memory) vkFreeMemory(device_, b.memory, nullptr);
  b = {};
}

anima::Result<Image> VulkanContext::create_image(uint32_t w, uint32_t h, VkFormat format,
                                                 VkImageUsageFlags usage,
                                                 VkImageAspectFlags aspect) {
  Image img;
  img.format = format;
  img.width = w;
  img.height = h;
  VkImageCreateInfo ici{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
  ici.imageType = VK_IMAGE_TYPE_2D;
  ici.format = format;
  ici.extent = {w, h, 1};
  ici.mipLevels = 1;
  ici.arrayLayers = 1;
  ici.samples = VK_SAMPLE_COUNT_1_BIT;
  ici.tiling = VK_IMAGE_TILING_OPTIMAL;
  ici.usage = usage;
  ici.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  GAME_VK_TRY(vkCreateImage(device_, &ici, nullptr, &img.image));
  VkMemoryRequirements req;
  vkGetImageMemoryRequirements(device_, img.image, &req);
  auto type = memory_type(req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
  if (!type) return type.error();
  VkMemoryAllocateInfo mai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  mai.allocationSize = req.size;
  mai.memoryTypeIndex = *type;
  GAME_VK_TRY(vkAllocateMemory(device_, &mai, nullptr, &img.memory));
  GAME_VK_TRY(vkBindImageMemory(device_, img.image, img.memory, 0));
  VkImageViewCreateInfo vci{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
  vci.image = img.image;
  vci.viewType = VK_IMAGE_VIEW_TYPE_2D;
  vci.format = format;
  vci.subresourceRange = {aspect, 0, 1, 0, 1};
  GAME_VK_TRY(vkCreateImageView(device_, &vci, nullptr, &img.view));
  return img;
}

void VulkanContext::destroy(Image& i) {
  if (i.view) vkDestroyImageView(device_, i.view, nullptr);
  if (i.image) vkDestroyImage(device_, i.image, nullptr);
  if (i.memory) vkFreeMemory(device_, i.memory, nullptr);
  i = {};
}

anima::Result<void> VulkanContext::run_once(const std::function<void(VkCommandBuffer)>& fn) {
  VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  ai.commandPool = pool_;
  ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  ai.commandBufferCount = 1;
  VkCommandBuffer cmd;
  GAME_VK_TRY(vkAllocateCommandBuffers(device_, &ai, &cmd));
  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  vkBeginCommandBuffer(cmd, &bi);
  fn(cmd);
  vkEndCommandBuffer(cmd);
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.commandBufferCount = 1;
  si.pCommandBuffers = &cmd;
  const VkResult r = vkQueueSubmit(queue_, 1, &si, VK_NULL_HANDLE);
  if (r == VK_SUCCESS) vkQueueWaitIdle(queue_);
  vkFreeCommandBuffers(device_, pool_, 1, &cmd);
  GAME_VK_TRY(r);
  return {};
}

anima::Result<Buffer> VulkanContext::upload_buffer(const void* data, VkDeviceSize size,
                                                   VkBufferUsageFlags usage) {
  auto staging = create_buffer(size, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, true);
  if (!staging) return staging.error();
  std::memcpy(staging->mapped, data, size);
  auto dst = create_buffer(size, usage | VK_BUFFER_USAGE_TRANSFER_DST_BIT, false);
  if (!dst) {
    destroy(*staging);
    return dst.error();
  }
  auto r = run_once([&](VkCommandBuffer cmd) {
    VkBufferCopy copy{0, 0, size};
    vkCmdCopyBuffer(cmd, staging->buffer, dst->buffer, 1, &copy);
  });
  destroy(*staging);
  if (!r) {
    destroy(*dst);
    return r.error();
  }
  return dst;
}

void image_barrier(VkCommandBuffer cmd, VkImage image, VkImageAspectFlags aspect,
                   VkImageLayout from, VkImageLayout to, VkPipelineStageFlags src_stage,
                   VkAccessFlags src_access, VkPipelineStageFlags dst_stage,
                   VkAccessFlags dst_access) {
  VkImageMemoryBarrier b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
  b.oldLayout = from;
  b.newLayout = to;
  b.srcAccessMask = src_access;
  b.dstAccessMask = dst_access;
  b.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  b.image = image;
  b.subresourceRange = {aspect, 0, 1, 0, 1};
  vkCmdPipelineBarrier(cmd, src_stage, dst_stage, 0, 0, nullptr, 0, nullptr, 1, &b);
}

}  // namespace game
