// VulkanContext: instance, device, queue and the small allocation helpers the sample renderer uses.
//
// Vulkan 1.2, one graphics queue (that can also present when a surface is given). The physical
// device is chosen discrete > integrated > virtual > CPU (lavapipe), or by a name substring. With
// validation on, VK_LAYER_KHRONOS_validation and a debug messenger count every warning and error;
// the counts are reported at exit and make the game fail, so a test run catches them. Errors are
// values with one-line messages ("no Vulkan device found", "vkCreateDevice failed: ..."). Every
// allocation here happens at start-up or on resize, never per frame.
#pragma once

#include <vulkan/vulkan.h>

#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "anima/core/result.h"

namespace game {

const char* vk_result_name(VkResult r);

#define GAME_VK_TRY(expr)                                                                   \
  do {                                                                                      \
    const VkResult game_vk_r_ = (expr);                                                     \
    if (game_vk_r_ != VK_SUCCESS)                                                           \
      return anima::make_error(std::string(#expr).substr(0, std::string(#expr).find('(')) + \
                               " failed: " + ::game::vk_result_name(game_vk_r_));           \
  } while (0)

struct Buffer {
  VkBuffer buffer = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  VkDeviceSize size = 0;
  void* mapped = nullptr;  // persistently mapped when host visible
};

struct Image {
  VkImage image = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  VkImageView view = VK_NULL_HANDLE;
  VkFormat format = VK_FORMAT_UNDEFINED;
  uint32_t width = 0, height = 0;
};

struct ContextOptions {
  bool validation = false;
  std::vector<const char*> instance_extensions;  // e.g. from glfwGetRequiredInstanceExtensions
  std::string gpu;                               // device name substring, empty: best
  // Creates the window surface once the instance exists (windowed mode); empty: headless.
  std::function<VkResult(VkInstance, VkSurfaceKHR*)> make_surface;
};

struct ValidationCounts {
  std::atomic<int> errors{0};
  std::atomic<int> warnings{0};
};

class VulkanContext {
 public:
  static anima::Result<std::unique_ptr<VulkanContext>> create(const ContextOptions& options);
  ~VulkanContext();
  VulkanContext(const VulkanContext&) = delete;
  VulkanContext& operator=(const VulkanContext&) = delete;

  VkInstance instance() const { return instance_; }
  VkPhysicalDevice physical() const { return physical_; }
  VkDevice device() const { return device_; }
  VkQueue queue() const { return queue_; }
  uint32_t queue_family() const { return family_; }
  VkSurfaceKHR surface() const { return surface_; }
  VkCommandPool command_pool() const { return pool_; }
  const VkPhysicalDeviceProperties& properties() const { return props_; }
  bool validation() const { return validation_; }
  const ValidationCounts& validation_counts() const { return counts_; }

  anima::Result<Buffer> create_buffer(VkDeviceSize size, VkBufferUsageFlags usage,
                                      bool host_visible);
  void destroy(Buffer& b);
  anima::Result<Image> create_image(uint32_t w, uint32_t h, VkFormat format,
                                    VkImageUsageFlags usage, VkImageAspectFlags aspect);
  void destroy(Image& i);
  // Uploads bytes into a device-local buffer through a staging copy (start-up only).
  anima::Result<Buffer> upload_buffer(const void* data, VkDeviceSize size,
                                      VkBufferUsageFlags usage);
  // Records `fn` into a one-time command buffer, submits it and waits.
  anima::Result<void> run_once(const std::function<void(VkCommandBuffer)>& fn);
  bool format_supports(VkFormat format, VkFormatFeatureFlags features) const;

 private:
  VulkanContext() = default;
  anima::Result<uint32_t> memory_type(uint32_t bits, VkMemoryPropertyFlags flags) const;

  VkInstance instance_ = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
  VkSurfaceKHR surface_ = VK_NULL_HANDLE;
  VkPhysicalDevice physical_ = VK_NULL_HANDLE;
  VkDevice device_ = VK_NULL_HANDLE;
  VkQueue queue_ = VK_NULL_HANDLE;
  uint32_t family_ = 0;
  VkCommandPool pool_ = VK_NULL_HANDLE;
  VkPhysicalDeviceProperties props_{};
  VkPhysicalDeviceMemoryProperties mem_{};
  bool validation_ = false;
  ValidationCounts counts_;
};

// Layout transition barrier helper (whole image, one mip, one layer).
void image_barrier(VkCommandBuffer cmd, VkImage image, VkImageAspectFlags aspect,
                   VkImageLayout from, VkImageLayout to, VkPipelineStageFlags src_stage,
                   VkAccessFlags src_access, VkPipelineStageFlags dst_stage,
                   VkAccessFlags dst_access);

}  // namespace game
