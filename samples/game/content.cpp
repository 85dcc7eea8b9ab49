#include "content.h"

#include <algorithm>
#include <filesystem>
#include <optional>

#include "anima/core/pack.h"
#include "anima/core/pose.h"
#include "anima/core/sections.h"
#include "anima/registry/registry.h"
#include "builtin_rig.h"
#include "geometry.h"

namespace game {
namespace {

const glm::vec3 kBodyColor(0.85f, 0.85f, 0.85f);

float rest_height(const anima::Skeleton& s) {
  std::vector<glm::mat4> m(static_cast<size_t>(s.joint_count()));
  anima::fk_matrices(s, s.rest_pose(), m);
  float lo = 1e9f, hi = -1e9f;
  for (const glm::mat4& x : m) lo = std::min(lo, x[3].y), hi = std::max(hi, x[3].y);
  return std::max(hi - std::min(lo, 0.0f), 0.3f) + 0.15f;
}

void finish(CharacterAsset& a, const anima::SkinnedMesh* mesh) {
  const anima::Skeleton& s = a.model->skeleton();
  if (mesh) {
    a.mesh = mesh_from_skinned(*mesh, kBodyColor);
    a.inverse_bind = mesh->inverse_bind;
    a.has_vertex_colors = !mesh->colors.empty();
  } else {
    a.mesh = make_bone_body(s, kBodyColor, a.inverse_bind);
    a.generated_mesh = true;
  }
  a.height = rest_height(s);
  const float scale = a.height / 1.8f;
  a.triangles[0] = uint32_t(a.mesh.indices.size() / 3);
  for (int i = 0; i + 1 < CharacterAsset::kLods; ++i) {
    a.lods[i] = simplify_clustered(a.mesh, CharacterAsset::kLodCells[i] * scale);
    a.triangles[i + 1] = uint32_t(a.lods[i].indices.size() / 3);
  }
}

}  // namespace

int Content::pick(const std::string& name) const {
  for (size_t i = 0; i < characters.size(); ++i) {
    if (characters[i].model->name() == name) return static_cast<int>(i);
  }
  for (size_t i = 0; i < characters.size(); ++i) {
    if (characters[i].model->clip_for(anima::ClipRole::kWalk) >= 0) return static_cast<int>(i);
  }
  return 0;
}

anima::Result<void> load_pack(const std::string& path, Content& content) {
  auto bytes = anima::read_file_bytes(path);
  if (!bytes) return anima::make_error(bytes.error().message);
  // Every section kind the runtime knows is validated once, here.
  auto pack = anima::Pack::open(*bytes, &anima::default_section_registry());
  if (!pack) return anima::make_error(path + ": " + pack.error().message);
  const auto skeletons = pack->find_all(anima::kSectionSkeleton);
  if (skeletons.empty())
    return anima::make_error(path + ": no SKEL section (not a character pack)");
  if (pack->find(anima::kSectionClipSet) == nullptr &&
      pack->find(anima::latent::kSectionLatentModel) != nullptr) {
    // A model pack: kept (the Pack views its bytes) until every character has loaded.
    content.latent_packs.emplace_back(path, std::move(bytes).value());
    return {};
  }
  int added = 0;
  for (const anima::PackSection* skel : skeletons) {
    auto model = anima::CharacterModel::from_pack(*pack, skel->name);
    if (!model) {
      // A skeleton without clips (e.g. a mesh-only pack) is not an error unless nothing loads.
      if (skeletons.size() > 1) continue;
      return anima::make_error(path + ": " + model.error().message);
    }
    CharacterAsset a;
    a.source = path;
    a.model = std::make_unique<anima::CharacterModel>(std::move(model).value());
    std::optional<anima::MeshSection> mesh;
    for (const anima::PackSection* m : pack->find_all(anima::kSectionMesh)) {
      auto decoded = anima::decode_mesh(*m);
      if (!decoded) return anima::make_error(path + ": " + decoded.error().message);
      if (decoded->skeleton == skel->name) {
        mesh = std::move(decoded).value();
        break;
      }
    }
    if (mesh) {
      if (auto ok = mesh->mesh.validate(a.model->skeleton().joint_count()); !ok) {
        return anima::make_error(path + ": mesh '" + mesh->mesh.name + "': " + ok.error().message);
      }
      if (mesh->mesh.inverse_bind.size() != size_t(a.model->skeleton().joint_count())) {
        return anima::make_error(path + ": mesh '" + mesh->mesh.name +
                                 "' has the wrong number of inverse bind matrices");
      }
    }
    finish(a, mesh ? &mesh->mesh : nullptr);
    std::string latent_error;
    a.latents = LatentView::open_all(*pack, *a.model, latent_error);
    if (!latent_error.empty()) return anima::make_error(path + ": " + latent_error);
    content.characters.push_back(std::move(a));
    ++added;
  }
  if (added == 0) return anima::make_error(path + ": no skeleton with a clip set");
  return {};
}

anima::Result<void> finish_content(Content& content) {
  for (auto& [path, bytes] : content.latent_packs) {
    auto pack = anima::Pack::open(bytes);
    if (!pack) return anima::make_error(path + ": " + pack.error().message);
    bool used = false;
    for (CharacterAsset& a : content.characters) {
      std::string error;
      auto views = LatentView::open_all(*pack, *a.model, error);
      if (!error.empty()) return anima::make_error(path + ": " + error);
      used = used || !views.empty();
      for (auto& v : views) a.latents.push_back(std::move(v));
    }
    if (!used) {
      return anima::make_error(path +
                               ": its latent model fits no loaded character (skeleton name "
                               "and joint count must match a character pack)");
    }
  }
  content.latent_packs.clear();
  return {};
}

anima::Result<void> add_builtin(Content& content) {
  auto model = make_builtin_model();
  if (!model) return anima::make_error("builtin rig: " + model.error().message);
  CharacterAsset a;
  a.source = "builtin";
  a.model = std::make_unique<anima::CharacterModel>(std::move(model).value());
  finish(a, nullptr);
  content.characters.push_back(std::move(a));
  return {};
}

std::vector<std::string> list_packs(const std::string& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return out;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    if (e.is_regular_file(ec) && e.path().extension() == ".anpk") out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace game
