// Preview analysis (world poses, contacts, statistics) and PNG output.
#include <stb/stb_image_write.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "anima/bake/pack_writer.h"
#include "anima/bake/preview.h"
#include "anima/core/pose.h"
#include "preview_internal.h"

namespace anima::bake {
namespace preview {

std::vector<FootJoint> find_feet(const Skeleton& skeleton) {
  std::vector<FootJoint> out;
  const auto names = skeleton.names();
  std::vector<Transform> model(skeleton.joint_count());
  fk_transforms(skeleton, skeleton.rest_pose(), model);
  for (int j = 0; j < skeleton.joint_count(); ++j) {
    std::string lower = names[j];
    std::transform(lower.begin(), lower.end(), lower.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (lower.find("foot") == std::string::npos && lower.find("ankle") == std::string::npos &&
        lower.find("toe") == std::string::npos) {
      continue;
    }
    out.push_back({j, joint_side(skeleton, model, j)});
  }
  return out;
}

int joint_side(const Skeleton& skeleton, std::span<const Transform> rest_model, int joint) {
  if (skeleton.mirror()[joint] == joint) return 0;
  const float x = rest_model[joint].translation.x;
  return x > 1e-4f ? 1 : (x < -1e-4f ? -1 : 0);
}

}  // namespace preview

std::vector<Transform> clip_world_poses(const Skeleton& skeleton, const Clip& clip) {
  const int n = skeleton.joint_count();
  if (clip.joint_count() != n) return {};
  std::vector<Transform> out(static_cast<size_t>(clip.frame_count()) * n);
  for (int f = 0; f < clip.frame_count(); ++f) {
    std::span<Transform> model(out.data() + static_cast<size_t>(f) * n, n);
    fk_transforms(skeleton, clip.frame(f), model);
    if (clip.has_root_motion()) {
      const RootSample& r = clip.root_track()[f];
      Transform heading;
      heading.translation = glm::vec3(r.position.x, 0.0f, r.position.y);
      heading.rotation = quat_from_yaw(r.yaw);
      for (Transform& t : model) t = transform_mul(heading, t);
    }
  }
  return out;
}

std::vector<bool> detect_contacts(std::span<const glm::vec3> positions, float rate,
                                  const ContactOptions& options) {
  std::vector<bool> out(positions.size(), false);
  if (positions.empty()) return out;
  float lowest = positions[0].y;
  for (const glm::vec3& p : positions) lowest = std::min(lowest, p.y);
  const size_t n = positions.size();
  for (size_t i = 0; i < n; ++i) {
    const size_t a = i > 0 ? i - 1 : i, b = i + 1 < n ? i + 1 : i;
    float speed = 0.0f;
    if (b > a) {
      const glm::vec2 d(positions[b].x - positions[a].x, positions[b].z - positions[a].z);
      speed = glm::length(d) * rate / static_cast<float>(b - a);
    }
    out[i] = positions[i].y - lowest <= options.height && speed <= options.speed;
  }
  return out;
}

ClipStats clip_stats(const Skeleton& skeleton, const Clip& clip, const ContactOptions& contacts) {
  ClipStats s;
  s.name = clip.name();
  s.frames = clip.frame_count();
  s.duration = clip.duration();
  s.looping = clip.looping();
  s.root_motion = clip.has_root_motion();
  const auto track = clip.root_track();
  for (size_t i = 1; i < track.size(); ++i) {
    s.distance += glm::length(track[i].position - track[i - 1].position);
  }
  if (!track.empty()) s.turn = track.back().yaw - track.front().yaw;
  if (s.duration > 0.0f) {
    s.speed = s.distance / s.duration;
    s.turn_rate = s.turn / s.duration;
  }
  const std::vector<Transform> world = clip_world_poses(skeleton, clip);
  if (world.empty()) return s;
  const int n = skeleton.joint_count();
  const int hips = skeleton.find("Hips") >= 0 ? skeleton.find("Hips") : (n > 1 ? 1 : 0);
  s.min_hips_height = s.max_hips_height = world[hips].translation.y;
  for (int f = 0; f < clip.frame_count(); ++f) {
    const float y = world[static_cast<size_t>(f) * n + hips].translation.y;
    s.min_hips_height = std::min(s.min_hips_height, y);
    s.max_hips_height = std::max(s.max_hips_height, y);
  }
  for (const preview::FootJoint& foot : preview::find_feet(skeleton)) {
    std::vector<glm::vec3> path(clip.frame_count());
    for (int f = 0; f < clip.frame_count(); ++f) {
      path[f] = world[static_cast<size_t>(f) * n + foot.joint].translation;
    }
    const std::vector<bool> on = detect_contacts(path, clip.sample_rate(), contacts);
    FootStats fs;
    fs.joint = skeleton.names()[foot.joint];
    for (int f = 0; f < clip.frame_count();) {
      if (!on[f]) {
        ++f;
        continue;
      }
      int e = f;
      while (e < clip.frame_count() && on[e]) ++e;
      ++fs.contacts;
      fs.contact_frames += e - f;
      for (int i = f; i < e; ++i) {
        for (int k = i + 1; k < e; ++k) {
          const glm::vec2 d(path[i].x - path[k].x, path[i].z - path[k].z);
          fs.max_drift = std::max(fs.max_drift, glm::length(d));
        }
      }
      f = e;
    }
    s.feet.push_back(fs);
  }
  return s;
}

std::string format_clip_stats(const ClipStats& s) {
  char line[512];
  std::snprintf(line, sizeof line,
                "%-24s %4d frames %6.2f s %s  speed %5.2f m/s  turn %7.1f deg (%6.1f deg/s)  "
                "hips %.3f..%.3f m\n",
                s.name.c_str(), s.frames, s.duration, s.looping ? "loop" : "once", s.speed,
                s.turn * 57.29578f, s.turn_rate * 57.29578f, s.min_hips_height, s.max_hips_height);
  std::string out = line;
  for (const FootStats& f : s.feet) {
    std::snprintf(line, sizeof line, "    %-16s %2d contacts, %3d frames, max drift %.4f m\n",
                  f.joint.c_str(), f.contacts, f.contact_frames, f.max_drift);
    out += line;
  }
  return out;
}

Result<std::vector<std::byte>> encode_png(const Image& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgb.size() != static_cast<size_t>(image.width) * image.height * 3) {
    return make_error("preview: image of " + std::to_string(image.width) + "x" +
                      std::to_string(image.height) + " has " + std::to_string(image.rgb.size()) +
                      " bytes of RGB");
  }
  std::vector<std::byte> out;
  auto sink = [](void* context, void* data, int size) {
    auto* bytes = static_cast<std::vector<std::byte>*>(context);
    const auto* p = static_cast<const std::byte*>(data);
    bytes->insert(bytes->end(), p, p + size);
  };
  if (!stbi_write_png_to_func(sink, &out, image.width, image.height, 3, image.rgb.data(),
                              image.width * 3)) {
    return make_error("preview: PNG encoding failed");
  }
  return out;
}

Result<void> write_png(const std::string& path, const Image& image) {
  auto png = encode_png(image);
  if (!png.ok()) return png.error();
  return write_file_atomic(path, *png);
}

}  // namespace anima::bake
