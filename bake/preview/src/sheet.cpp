// Contact sheets: the layout and drawing of render_clip_sheet and render_library_sheet.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "anima/bake/preview.h"
#include "anima/core/pose.h"
#include "anima/bake/canvas.h"
#include "preview_internal.h"

namespace anima::bake {
namespace {

using preview::Canvas;
using preview::Rect;
using preview::Rgb;

constexpr int kMaxFrames = 64;
constexpr int kMaxClips = 256;
// Bones longer than this are connectors (a ground-level root to the hips) and are not drawn.
constexpr float kConnectorBone_m = 0.7f;

const Rgb kBackground(0.11f, 0.12f, 0.15f);
const Rgb kPanel(0.16f, 0.17f, 0.21f);
const Rgb kGrid(0.23f, 0.24f, 0.29f);
const Rgb kGround(0.55f, 0.55f, 0.50f);
const Rgb kText(0.85f, 0.86f, 0.88f);
const Rgb kDim(0.55f, 0.56f, 0.60f);
const Rgb kLeft(0.35f, 0.60f, 1.00f);
const Rgb kRight(1.00f, 0.52f, 0.22f);
const Rgb kCentre(0.88f, 0.88f, 0.88f);
const Rgb kRootPath(0.95f, 0.85f, 0.30f);

Rgb side_color(int side) { return side > 0 ? kLeft : (side < 0 ? kRight : kCentre); }

// Orthographic camera onto a panel: screen right, screen up and into-screen axes (world).
struct View {
  Rect rect;
  glm::vec3 right, up, into;
  glm::vec3 centre{0.0f};
  float scale = 100.0f;  // px per metre

  glm::vec3 project(const glm::vec3& p) const {
    const glm::vec3 d = p - centre;
    return {rect.x + 0.5f * rect.w + glm::dot(d, right) * scale,
            rect.y + 0.5f * rect.h - glm::dot(d, up) * scale, glm::dot(d, into)};
  }
  glm::vec2 xy(const glm::vec3& p) const { return glm::vec2(project(p)); }
};

View side_view(const Rect& r, const glm::vec3& centre, float scale) {
  // Seen from the character's right: forward (+Z) to the right, +Y up.
  return {r, {0, 0, 1}, {0, 1, 0}, {1, 0, 0}, centre, scale};
}
View top_view(const Rect& r, const glm::vec3& centre, float scale) {
  // Seen from above: forward (+Z) to the right, the character's left (+X) up.
  return {r, {0, 0, 1}, {1, 0, 0}, {0, -1, 0}, centre, scale};
}

// Everything the sheets need about one clip, computed once.
struct ClipData {
  const Clip* clip = nullptr;
  std::vector<Transform> world;  // root track applied
  std::vector<Transform> local;  // model space without the root track (heading-local)
  std::vector<int> side;         // per joint
  std::vector<preview::FootJoint> feet;
  std::vector<std::vector<bool>> contact;  // per foot, per frame
  Transform align;  // turns the first heading to +Z and its position to the origin
  int joints = 0;
  float top = 0.0f;  // highest joint over the clip, m

  glm::vec3 at(const std::vector<Transform>& poses, int f, int j) const {
    return poses[static_cast<size_t>(f) * joints + j].translation;
  }
};

ClipData analyse(const Skeleton& skeleton, const Clip& clip) {
  ClipData d;
  d.clip = &clip;
  d.joints = skeleton.joint_count();
  d.world = clip_world_poses(skeleton, clip);
  d.local.resize(d.world.size());
  for (int f = 0; f < clip.frame_count(); ++f) {
    fk_transforms(skeleton, clip.frame(f),
                  std::span<Transform>(d.local.data() + static_cast<size_t>(f) * d.joints, d.joints));
  }
  std::vector<Transform> rest(d.joints);
  fk_transforms(skeleton, skeleton.rest_pose(), rest);
  for (int j = 0; j < d.joints; ++j) d.side.push_back(preview::joint_side(skeleton, rest, j));
  for (const Transform& t : d.world) d.top = std::max(d.top, t.translation.y);
  d.feet = preview::find_feet(skeleton);
  for (const preview::FootJoint& foot : d.feet) {
    std::vector<glm::vec3> path(clip.frame_count());
    for (int f = 0; f < clip.frame_count(); ++f) path[f] = d.at(d.world, f, foot.joint);
    d.contact.push_back(detect_contacts(path, clip.sample_rate()));
  }
  if (clip.has_root_motion()) {
    const RootSample& r = clip.root_track().front();
    Transform h;
    h.translation = glm::vec3(r.position.x, 0.0f, r.position.y);
    h.rotation = quat_from_yaw(r.yaw);
    d.align = transform_inverse(h);
  }
  return d;
}

// Skinned mesh in model space for one pose, flat shaded with one light.
void draw_mesh(Canvas& canvas, const View& view, const SkinnedMesh& mesh,
               std::span<const Transform> pose, const Transform& to_view) {
  std::vector<glm::mat4> skin(pose.size());
  for (size_t j = 0; j < pose.size() && j < mesh.inverse_bind.size(); ++j) {
    skin[j] = transform_to_mat4(transform_mul(to_view, pose[j])) * mesh.inverse_bind[j];
  }
  std::vector<glm::vec3> world(mesh.positions.size());
  for (size_t v = 0; v < mesh.positions.size(); ++v) {
    glm::vec4 p(0.0f);
    for (int k = 0; k < 4; ++k) {
      const float w = mesh.weights[v][k];
      if (w > 0.0f) p += w * (skin[mesh.joints[v][k]] * glm::vec4(mesh.positions[v], 1.0f));
    }
    world[v] = glm::vec3(p);
  }
  const glm::vec3 light = glm::normalize(-view.into + 0.9f * view.up - 0.4f * view.right);
  for (size_t i = 0; i + 2 < mesh.indices.size(); i += 3) {
    const glm::vec3& a = world[mesh.indices[i]];
    const glm::vec3& b = world[mesh.indices[i + 1]];
    const glm::vec3& c = world[mesh.indices[i + 2]];
    glm::vec3 n = glm::cross(b - a, c - a);
    const float len = glm::length(n);
    if (len < 1e-12f) continue;
    n /= len;
    const Rgb base = mesh.colors.empty()
                         ? Rgb(0.7f)
                         : (mesh.colors[mesh.indices[i]] + mesh.colors[mesh.indices[i + 1]] +
                            mesh.colors[mesh.indices[i + 2]]) / 3.0f;
    const float shade = 0.32f + 0.68f * std::max(0.0f, glm::dot(n, light));
    canvas.triangle(view.project(a), view.project(b), view.project(c), base * shade, view.rect);
  }
}

void draw_skeleton(Canvas& canvas, const View& view, const Skeleton& skeleton,
                   std::span<const Transform> pose, const Transform& to_view,
                   const std::vector<int>& side, float width, float dim) {
  const auto parents = skeleton.parents();
  const auto rest = skeleton.rest_pose();
  for (int j = 0; j < skeleton.joint_count(); ++j) {
    const int p = parents[j];
    if (p < 0 || glm::length(rest[j].translation) > kConnectorBone_m) continue;
    const glm::vec3 a = transform_point(to_view, pose[p].translation);
    const glm::vec3 b = transform_point(to_view, pose[j].translation);
    canvas.line(view.xy(a), view.xy(b), side_color(side[j]) * dim, width, view.rect);
  }
}

// Ground line and 1 m grid ticks of a side view.
void draw_ground(Canvas& canvas, const View& view) {
  const float half = 0.5f * view.rect.w / view.scale;
  const float z0 = std::floor(view.centre.z - half), z1 = std::ceil(view.centre.z + half);
  for (float z = z0; z <= z1; z += 1.0f) {
    canvas.line(view.xy({0, 0, z}), view.xy({0, 2.0f, z}), kGrid, 1.0f, view.rect);
  }
  const glm::vec2 g0 = view.xy({0, 0, view.centre.z - half}), g1 = view.xy({0, 0, view.centre.z + half});
  canvas.line(g0, g1, kGround, 2.0f, view.rect);
}

void draw_grid_top(Canvas& canvas, const View& view) {
  const float hx = 0.5f * view.rect.h / view.scale, hz = 0.5f * view.rect.w / view.scale;
  for (float z = std::floor(view.centre.z - hz); z <= view.centre.z + hz; z += 1.0f) {
    canvas.line(view.xy({view.centre.x - hx, 0, z}), view.xy({view.centre.x + hx, 0, z}), kGrid, 1.0f, view.rect);
  }
  for (float x = std::floor(view.centre.x - hx); x <= view.centre.x + hx; x += 1.0f) {
    canvas.line(view.xy({x, 0, view.centre.z - hz}), view.xy({x, 0, view.centre.z + hz}), kGrid, 1.0f, view.rect);
  }
}

// Foot trajectories over the whole clip with contact frames as dots, and (top views) the root
// path with a heading tick every 10 frames.
void draw_trajectories(Canvas& canvas, const View& view, const ClipData& d, bool root_path) {
  const int frames = d.clip->frame_count();
  for (size_t k = 0; k < d.feet.size(); ++k) {
    const Rgb c = side_color(d.feet[k].side);
    for (int f = 0; f + 1 < frames; ++f) {
      const glm::vec3 a = transform_point(d.align, d.at(d.world, f, d.feet[k].joint));
      const glm::vec3 b = transform_point(d.align, d.at(d.world, f + 1, d.feet[k].joint));
      canvas.line(view.xy(a), view.xy(b), c * 0.55f, 1.0f, view.rect);
    }
    for (int f = 0; f < frames; ++f) {
      if (!d.contact[k][f]) continue;
      const glm::vec3 p = transform_point(d.align, d.at(d.world, f, d.feet[k].joint));
      canvas.dot(view.xy(p), 2.2f, c, view.rect);
    }
  }
  if (!root_path || !d.clip->has_root_motion()) return;
  const auto track = d.clip->root_track();
  auto ground = [&](const RootSample& r) {
    return transform_point(d.align, glm::vec3(r.position.x, 0.0f, r.position.y));
  };
  for (size_t f = 0; f + 1 < track.size(); ++f) {
    canvas.line(view.xy(ground(track[f])), view.xy(ground(track[f + 1])), kRootPath, 1.5f, view.rect);
  }
  for (size_t f = 0; f < track.size(); f += 10) {
    const glm::vec3 p = ground(track[f]);
    const glm::vec3 fwd = d.align.rotation * quat_from_yaw(track[f].yaw) * glm::vec3(0, 0, 0.25f);
    canvas.line(view.xy(p), view.xy(p + fwd), kRootPath, 1.0f, view.rect);
  }
}

// Extent (min, max) of all joints over the clip after `align`, on the axis.
glm::vec2 extent(const ClipData& d, const glm::vec3& axis) {
  glm::vec2 e(1e9f, -1e9f);
  for (const Transform& t : d.world) {
    const float v = glm::dot(transform_point(d.align, t.translation), axis);
    e = glm::vec2(std::min(e.x, v), std::max(e.y, v));
  }
  return e;
}

std::vector<int> sample_frames(const Clip& clip, int n) {
  std::vector<int> out;
  const int last = clip.frame_count() - 1;
  for (int i = 0; i < n; ++i) {
    out.push_back(n == 1 ? 0 : static_cast<int>(std::lround(static_cast<double>(i) * last / (n - 1))));
  }
  return out;
}

std::string summary(const Skeleton& skeleton, const Clip& clip) {
  const ClipStats s = clip_stats(skeleton, clip);
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s  %.2fs %df %s  %.2f m/s  %.0f deg/s", clip.name().c_str(),
                s.duration, s.frames, s.looping ? "loop" : "once", s.speed, s.turn_rate * 57.29578f);
  return buf;
}

// One side-view panel of frame f in the heading-local frame (the body stays centred).
void draw_panel(Canvas& canvas, const Rect& r, const Skeleton& skeleton, const ClipData& d,
                const SkinnedMesh* mesh, const PreviewOptions& o, int f, bool label) {
  canvas.fill(r, kPanel);
  canvas.clear_depth(r);
  const std::span<const Transform> pose(d.local.data() + static_cast<size_t>(f) * d.joints, d.joints);
  Transform centre;  // clips without a root track are centred on their root joint
  if (!d.clip->has_root_motion()) {
    centre.translation = glm::vec3(pose[0].translation.x, 0.0f, pose[0].translation.z);
  }
  // Tall enough for the highest joint of the clip plus a head above it (a jump), the same for
  // every panel of a clip.
  const float top = std::max(d.top + 0.3f, 1.95f), bottom = -0.1f;
  const float scale = static_cast<float>(r.h) / (top - bottom);
  const View view = side_view(r, glm::vec3(0.0f, 0.5f * (top + bottom), 0.0f), scale);
  draw_ground(canvas, view);
  const Transform to_view = transform_inverse(centre);
  if (mesh && o.mesh) draw_mesh(canvas, view, *mesh, pose, to_view);
  if (o.skeleton) {
    draw_skeleton(canvas, view, skeleton, pose, to_view, d.side, mesh && o.mesh ? 1.0f : 2.0f,
                  mesh && o.mesh ? 0.8f : 1.0f);
  }
  if (label) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%d %.2fS", f, f / d.clip->sample_rate());
    canvas.text(r.x + 4, r.y + r.h - 11, buf, kDim, 1, r);
  }
}

// Whole-clip top view fitted into r.
void draw_top(Canvas& canvas, const Rect& r, const Skeleton& skeleton, const ClipData& d,
              const std::vector<int>& frames) {
  canvas.fill(r, kPanel);
  const glm::vec2 ez = extent(d, {0, 0, 1}), ex = extent(d, {1, 0, 0});
  const float scale = std::min(r.w / (ez.y - ez.x + 0.6f), r.h / (ex.y - ex.x + 0.6f));
  const View view = top_view(r, glm::vec3(0.5f * (ex.x + ex.y), 0.0f, 0.5f * (ez.x + ez.y)), scale);
  draw_grid_top(canvas, view);
  for (int f : frames) {
    const std::span<const Transform> pose(d.world.data() + static_cast<size_t>(f) * d.joints, d.joints);
    draw_skeleton(canvas, view, skeleton, pose, d.align, d.side, 1.0f, 0.45f);
  }
  draw_trajectories(canvas, view, d, true);
}

}  // namespace

Result<Image> render_clip_sheet(const Skeleton& skeleton, const Clip& clip,
                                const SkinnedMesh* mesh, const PreviewOptions& options) {
  if (clip.joint_count() != skeleton.joint_count()) {
    return make_error("preview: clip '" + clip.name() + "' has " +
                      std::to_string(clip.joint_count()) + " joints, the skeleton " +
                      std::to_string(skeleton.joint_count()));
  }
  if (options.frames < 1 || options.frames > kMaxFrames) {
    return make_error("preview: --frames must be 1.." + std::to_string(kMaxFrames));
  }
  const ClipData d = analyse(skeleton, clip);
  const std::vector<int> frames = sample_frames(clip, options.frames);
  const int pw = 170, ph = 230, margin = 8, title = 26;
  const int width = std::max(options.frames * pw, 680) + 2 * margin;
  const int inner = width - 2 * margin;
  const int side_h = 240, top_h = 300;
  const int height = title + ph + side_h + top_h + 4 * margin;
  Canvas canvas(width, height, kBackground);
  const Rect all{0, 0, width, height};
  canvas.text(margin, 6, summary(skeleton, clip), kText, 2, all);

  int y = title + margin;
  for (int i = 0; i < options.frames; ++i) {
    draw_panel(canvas, {margin + i * pw, y, pw - 4, ph}, skeleton, d, mesh, options, frames[i], true);
  }
  y += ph + margin;

  // Side strip: the whole clip in its aligned world, ghosts at the sampled frames.
  const Rect side{margin, y, inner, side_h};
  canvas.fill(side, kPanel);
  const glm::vec2 ez = extent(d, {0, 0, 1});
  const float side_scale = std::min(inner / (ez.y - ez.x + 0.6f), side_h / 2.1f);
  const View sv = side_view(side, glm::vec3(0.0f, 0.95f, 0.5f * (ez.x + ez.y)), side_scale);
  draw_ground(canvas, sv);
  for (int f : frames) {
    const std::span<const Transform> pose(d.world.data() + static_cast<size_t>(f) * d.joints, d.joints);
    draw_skeleton(canvas, sv, skeleton, pose, d.align, d.side, 1.0f, 0.6f);
  }
  draw_trajectories(canvas, sv, d, false);
  y += side_h + margin;

  draw_top(canvas, {margin, y, inner, top_h}, skeleton, d, frames);
  return Image{canvas.width(), canvas.height(), canvas.rgb()};
}

Result<Image> render_library_sheet(const Skeleton& skeleton, std::span<const Clip> clips,
                                   const SkinnedMesh* mesh, const PreviewOptions& options) {
  if (clips.empty()) return make_error("preview: no clips to draw");
  if (clips.size() > static_cast<size_t>(kMaxClips)) {
    return make_error("preview: " + std::to_string(clips.size()) + " clips, at most " +
                      std::to_string(kMaxClips) + " fit on one sheet");
  }
  if (options.frames < 1 || options.frames > kMaxFrames) {
    return make_error("preview: --frames must be 1.." + std::to_string(kMaxFrames));
  }
  for (const Clip& c : clips) {
    if (c.joint_count() != skeleton.joint_count()) {
      return make_error("preview: clip '" + c.name() + "' does not match the skeleton");
    }
  }
  const int pw = 120, ph = 160, tw = 260, label = 18, margin = 6;
  const int width = options.frames * pw + tw + 2 * margin;
  const int row = label + ph + margin;
  const int height = static_cast<int>(clips.size()) * row + margin;
  Canvas canvas(width, height, kBackground);
  const Rect all{0, 0, width, height};
  for (size_t i = 0; i < clips.size(); ++i) {
    const Clip& clip = clips[i];
    const ClipData d = analyse(skeleton, clip);
    const std::vector<int> frames = sample_frames(clip, options.frames);
    const int y = margin + static_cast<int>(i) * row;
    canvas.text(margin, y + 3, summary(skeleton, clip), kText, 1, all);
    for (int k = 0; k < options.frames; ++k) {
      draw_panel(canvas, {margin + k * pw, y + label, pw - 3, ph}, skeleton, d, mesh, options,
                 frames[k], false);
    }
    draw_top(canvas, {margin + options.frames * pw, y + label, tw, ph}, skeleton, d, frames);
  }
  return Image{canvas.width(), canvas.height(), canvas.rgb()};
}

}  // namespace anima::bake
