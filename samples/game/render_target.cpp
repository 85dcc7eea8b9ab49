// Render targets and the per-frame submit: an offscreen RGBA8 image for headless runs and
// screenshots (B8G8R8A8, following the window's size, with RendererConfig::copy_out), or a window
// swapchain (recreated when the window size changes).
#include <algorithm>
#include <cstring>

#include "renderer.h"

namespace game {

uint32_t Renderer::image_count() const {
  return std::max<uint32_t>(static_cast<uint32_t>(images_.size()), kFramesInFlight);
}

anima::Result<void> Renderer::create_target(uint32_t w, uint32_t h) {
  VkDevice dev = ctx_.device();
  w = std::max<uint32_t>(w, 1);
  h = std::max<uint32_t>(h, 1);
  if (headless()) {
    color_format_ = config_.copy_out ? VK_FORMAT_B8G8R8A8_UNORM : VK_FORMAT_R8G8B8A8_UNORM;
    auto img = ctx_.create_image(
        w, h, color_format_, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
        VK_IMAGE_ASPECT_COLOR_BIT);
    if (!img) return img.error();
    offscreen_ = *img;
    images_ = {offscreen_.image};
    views_ = {offscreen_.view};
    extent_ = {w, h};
    for (Buffer& b : readback_) {
      auto rb = ctx_.create_buffer(VkDeviceSize(w) * h * 4, VK_BUFFER_USAGE_TRANSFER_DST_BIT, true);
      if (!rb) return rb.error();
      b = *rb;
    }
  } else {
    VkSurfaceCapabilitiesKHR caps;
    GAME_VK_TRY(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(ctx_.physical(), ctx_.surface(), &caps));
    uint32_t n = 0;
    vkGetPhysicalDeviceSurfaceFormatsKHR(ctx_.physical(), ctx_.surface(), &n, nullptr);
    std::vector<VkSurfaceFormatKHR> formats(n);
    vkGetPhysicalDeviceSurfaceFormatsKHR(ctx_.physical(), ctx_.surface(), &n, formats.data());
    if (formats.empty()) return anima::make_error("the window surface offers no formats");
    // UNORM: the shaders apply the sRGB curve themselves, and the HUD expects UNORM blending.
    VkSurfaceFormatKHR chosen = formats[0];
    for (const auto& f : formats) {
      if ((f.format == VK_FORMAT_B8G8R8A8_UNORM || f.format == VK_FORMAT_R8G8B8A8_UNORM) &&
          f.colorSpace == VK_COLOR_SPACE_SRGB_NONLINEAR_KHR) {
        chosen = f;
        break;
      }
    }
    if (main_pass_ && chosen.format != color_format_) {
      return anima::make_error("the window surface changed its pixel format");
    }
    color_format_ = chosen.format;
    n = 0;
    vkGetPhysicalDeviceSurfacePresentModesKHR(ctx_.physical(), ctx_.surface(), &n, nullptr);
    std::vector<VkPresentModeKHR> modes(n);
    vkGetPhysicalDeviceSurfacePresentModesKHR(ctx_.physical(), ctx_.surface(), &n, modes.data());
    VkPresentModeKHR mode = VK_PRESENT_MODE_FIFO_KHR;
    if (!config_.vsync) {
      for (VkPresentModeKHR m : {VK_PRESENT_MODE_MAILBOX_KHR, VK_PRESENT_MODE_IMMEDIATE_KHR}) {
        if (std::find(modes.begin(), modes.end(), m) != modes.end()) {
          mode = m;
          break;
        }
      }
    }
    extent_ = caps.currentExtent.width != UINT32_MAX ? caps.currentExtent : VkExtent2D{w, h};
    extent_.width = std::clamp(extent_.width, caps.minImageExtent.width, caps.maxImageExtent.width);
    extent_.height =
        std::clamp(extent_.height, caps.minImageExtent.height, caps.maxImageExtent.height);
    if (extent_.width == 0 || extent_.height == 0) return {};  // minimised
    uint32_t count = std::max<uint32_t>(caps.minImageCount + 1, 2);
    if (caps.maxImageCount) count = std::min(count, caps.maxImageCount);
    VkSwapchainCreateInfoKHR sci{VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR};
    sci.surface = ctx_.surface();
    sci.minImageCount = count;
    sci.imageFormat = chosen.format;
    sci.imageColorSpace = chosen.colorSpace;
    sci.imageExtent = extent_;
    sci.imageArrayLayers = 1;
    sci.imageUsage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT;
    sci.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
    sci.preTransform = caps.currentTransform;
    sci.compositeAlpha = VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR;
    if (!(caps.supportedCompositeAlpha & VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR)) {
      sci.compositeAlpha = VK_COMPOSITE_ALPHA_INHERIT_BIT_KHR;
    }
    sci.presentMode = mode;
    sci.clipped = VK_TRUE;
    GAME_VK_TRY(vkCreateSwapchainKHR(dev, &sci, nullptr, &swapchain_));
    n = 0;
    vkGetSwapchainImagesKHR(dev, swapchain_, &n, nullptr);
    images_.resize(n);
    vkGetSwapchainImagesKHR(dev, swapchain_, &n, images_.data());
    views_.clear();
    for (VkImage img : images_) {
      VkImageViewCreateInfo vci{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
      vci.image = img;
      vci.viewType = VK_IMAGE_VIEW_TYPE_2D;
      vci.format = color_format_;
      vci.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
      VkImageView v;
      GAME_VK_TRY(vkCreateImageView(dev, &vci, nullptr, &v));
      views_.push_back(v);
      VkSemaphoreCreateInfo si{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
      VkSemaphore s;
      GAME_VK_TRY(vkCreateSemaphore(dev, &si, nullptr, &s));
      rendered_.push_back(s);
    }
  }
  auto depth =
      ctx_.create_image(extent_.width, extent_.height, depth_format_,
                        VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT, VK_IMAGE_ASPECT_DEPTH_BIT);
  if (!depth) return depth.error();
  depth_ = *depth;
  return {};
}

anima::Result<void> Renderer::create_framebuffers() {
  for (VkImageView v : views_) {
    VkImageView att[2] = {v, depth_.view};
    VkFramebufferCreateInfo fci{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
    fci.renderPass = main_pass_;
    fci.attachmentCount = 2;
    fci.pAttachments = att;
    fci.width = extent_.width;
    fci.height = extent_.height;
    fci.layers = 1;
    VkFramebuffer fb;
    GAME_VK_TRY(vkCreateFramebuffer(ctx_.device(), &fci, nullptr, &fb));
    framebuffers_.push_back(fb);
  }
  return {};
}

void Renderer::destroy_target() {
  VkDevice dev = ctx_.device();
  for (VkFramebuffer fb : framebuffers_) vkDestroyFramebuffer(dev, fb, nullptr);
  framebuffers_.clear();
  ctx_.destroy(depth_);
  if (headless()) {
    ctx_.destroy(offscreen_);
    for (Buffer& b : readback_) ctx_.destroy(b);
    for (bool& c : slot_captured_) c = false;
  } else {
    for (VkImageView v : views_) vkDestroyImageView(dev, v, nullptr);
    for (VkSemaphore s : rendered_) vkDestroySemaphore(dev, s, nullptr);
    rendered_.clear();
    if (swapchain_) vkDestroySwapchainKHR(dev, swapchain_, nullptr);
    swapchain_ = VK_NULL_HANDLE;
  }
  views_.clear();
  images_.clear();
}

anima::Result<bool> Renderer::begin_frame(uint32_t window_width, uint32_t window_height) {
  VkDevice dev = ctx_.device();
  Slot& s = slots_[slot_];
  GAME_VK_TRY(vkWaitForFences(dev, 1, &s.fence, VK_TRUE, UINT64_MAX));
  if (headless()) {
    if (!config_.copy_out || (extent_.width == window_width && extent_.height == window_height))
      return true;
    if (window_width == 0 || window_height == 0) return false;  // minimised
    vkDeviceWaitIdle(dev);
    destroy_target();
    if (auto r = create_target(window_width, window_height); !r) return r.error();
    if (auto r = create_framebuffers(); !r) return r.error();
    return true;
  }

  if (need_resize_ || extent_.width != window_width || extent_.height != window_height ||
      !swapchain_) {
    if (window_width == 0 || window_height == 0) return false;  // minimised
    vkDeviceWaitIdle(dev);
    destroy_target();
    if (auto r = create_target(window_width, window_height); !r) return r.error();
    if (!swapchain_) return false;
    if (auto r = create_framebuffers(); !r) return r.error();
    need_resize_ = false;
  }
  const VkResult r =
      vkAcquireNextImageKHR(dev, swapchain_, UINT64_MAX, s.acquired, VK_NULL_HANDLE, &image_index_);
  if (r == VK_ERROR_OUT_OF_DATE_KHR) {
    need_resize_ = true;
    return false;
  }
  if (r != VK_SUCCESS && r != VK_SUBOPTIMAL_KHR) {
    return anima::make_error(std::string("vkAcquireNextImageKHR failed: ") + vk_result_name(r));
  }
  if (r == VK_SUBOPTIMAL_KHR) need_resize_ = true;
  return true;
}

anima::Result<void> Renderer::end_frame(const FrameData& frame, Overlay* overlay, bool capture) {
  VkDevice dev = ctx_.device();
  Slot& s = slots_[slot_];
  write_uniforms(frame, slot_);
  GAME_VK_TRY(vkResetFences(dev, 1, &s.fence));
  vkResetCommandBuffer(s.cmd, 0);
  record(s.cmd, frame, overlay, capture);
  const VkPipelineStageFlags wait_stage = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.commandBufferCount = 1;
  si.pCommandBuffers = &s.cmd;
  if (!headless()) {
    si.waitSemaphoreCount = 1;
    si.pWaitSemaphores = &s.acquired;
    si.pWaitDstStageMask = &wait_stage;
    si.signalSemaphoreCount = 1;
    si.pSignalSemaphores = &rendered_[image_index_];
  }
  GAME_VK_TRY(vkQueueSubmit(ctx_.queue(), 1, &si, s.fence));
  if (!headless()) {
    VkPresentInfoKHR pi{VK_STRUCTURE_TYPE_PRESENT_INFO_KHR};
    pi.waitSemaphoreCount = 1;
    pi.pWaitSemaphores = &rendered_[image_index_];
    pi.swapchainCount = 1;
    pi.pSwapchains = &swapchain_;
    pi.pImageIndices = &image_index_;
    const VkResult r = vkQueuePresentKHR(ctx_.queue(), &pi);
    if (r == VK_ERROR_OUT_OF_DATE_KHR || r == VK_SUBOPTIMAL_KHR) {
      need_resize_ = true;
    } else if (r != VK_SUCCESS) {
      return anima::make_error(std::string("vkQueuePresentKHR failed: ") + vk_result_name(r));
    }
  }
  slot_ = (slot_ + 1) % kFramesInFlight;
  ++frame_;
  return {};
}

anima::Result<std::vector<uint8_t>> Renderer::read_pixels() {
  if (!headless() || !captured_) {
    return anima::make_error("no captured frame (screenshots need --headless)");
  }
  vkDeviceWaitIdle(ctx_.device());
  const size_t n = size_t(extent_.width) * extent_.height * 4;
  std::vector<uint8_t> pixels(n);
  std::memcpy(pixels.data(), readback_[captured_slot_].mapped, n);
  return pixels;
}

anima::Result<Renderer::Pixels> Renderer::previous_frame_pixels() {
  static_assert(kFramesInFlight == 2, "the previous frame's slot is the next one to record");
  if (!headless() || !slot_captured_[slot_]) return Pixels{};
  GAME_VK_TRY(vkWaitForFences(ctx_.device(), 1, &slots_[slot_].fence, VK_TRUE, UINT64_MAX));
  return Pixels{std::span<const uint8_t>(static_cast<const uint8_t*>(readback_[slot_].mapped),
                                         size_t(extent_.width) * extent_.height * 4),
                extent_.width, extent_.height};
}

void Renderer::wait_idle() { vkDeviceWaitIdle(ctx_.device()); }

}  // namespace game
