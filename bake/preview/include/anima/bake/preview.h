// Preview: look at motion without a GPU or a window. A small software rasterizer draws contact
// sheets of clips (side-view frames, a side trajectory strip and a top-view strip) into an RGB
// image and writes it as PNG; the analysis helpers it uses (world poses, foot contacts, clip
// statistics) are public so tests and tools measure exactly what the pictures show.
//
// What a sheet shows: the skinned mesh flat-shaded (when a mesh is given) with the skeleton drawn
// over it as lines, left limbs blue and right limbs orange (sides come from the mirror map and
// the rest pose: +X is the character's left); the ground line; foot-joint trajectories over the
// whole clip with contact frames marked as dots; on the top view, the root track path with
// heading ticks. Feet are the joints whose names contain "Foot", "Ankle" or "Toe" (any case).
//
// Contacts (detect_contacts): a frame is in contact when the point is within `height` of its
// lowest height over the clip and moves slower than `speed` horizontally. This is a viewing
// heuristic that works for any skeleton; content tests use stricter, character-aware checks.
//
// Costs: rendering is O(frames * (vertices + pixels)); a 17-clip library sheet takes well under
// a second. Nothing here throws; errors are values naming the problem.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "anima/core/clip.h"
#include "anima/core/mesh.h"
#include "anima/core/result.h"
#include "anima/core/skeleton.h"

namespace anima::bake {

struct Image {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgb;  // width * height * 3, top row first
};

struct PreviewOptions {
  int frames = 8;        // evenly spaced side-view frames per clip, 1..64
  bool mesh = true;      // draw the mesh when one is given
  bool skeleton = true;  // draw the skeleton lines
};

// Model-space transforms of every frame in the clip's world (the frame its root track is in):
// heading frame * FK. Frame-major, frame_count * joint_count entries.
std::vector<Transform> clip_world_poses(const Skeleton& skeleton, const Clip& clip);

struct ContactOptions {
  float height = 0.03f;  // m above the point's lowest height over the clip
  float speed = 0.4f;    // m/s, horizontal
};
// One flag per position (sampled at `rate` Hz).
std::vector<bool> detect_contacts(std::span<const glm::vec3> positions, float rate,
                                  const ContactOptions& options = {});

struct FootStats {
  std::string joint;
  int contact_frames = 0;
  int contacts = 0;        // separate contact intervals
  float max_drift = 0.0f;  // m, largest horizontal spread of the point within one interval
};

struct ClipStats {
  std::string name;
  int frames = 0;
  float duration = 0.0f;
  bool looping = false;
  bool root_motion = false;
  float distance = 0.0f;   // m, root track path length
  float speed = 0.0f;      // m/s, path length / duration
  float turn = 0.0f;       // rad, last yaw - first yaw
  float turn_rate = 0.0f;  // rad/s
  float min_hips_height = 0.0f, max_hips_height = 0.0f;  // m, joint 1 (or 0) in world
  std::vector<FootStats> feet;
};

ClipStats clip_stats(const Skeleton& skeleton, const Clip& clip,
                     const ContactOptions& contacts = {});
// One line per clip, then one per foot joint.
std::string format_clip_stats(const ClipStats& stats);

// One clip: a row of side-view frames, a side strip and a top strip.
Result<Image> render_clip_sheet(const Skeleton& skeleton, const Clip& clip,
                                const SkinnedMesh* mesh, const PreviewOptions& options = {});
// Many clips: one row per clip (side-view frames and a top view), labelled.
Result<Image> render_library_sheet(const Skeleton& skeleton, std::span<const Clip> clips,
                                   const SkinnedMesh* mesh, const PreviewOptions& options = {});

Result<std::vector<std::byte>> encode_png(const Image& image);
// Atomic (temporary file + rename).
Result<void> write_png(const std::string& path, const Image& image);

}  // namespace anima::bake
