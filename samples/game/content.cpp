#include "content.h"

#include <algorithm>
#include <filesystem>
#include <optional>

#include "anima/core/pack.h"
#include "anima/core/pose.h"
#include "anima/core/sections.h"
#include "anima/bake/matching/database.h"
#include "anima/matching/motion_matching.h"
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
  for (const anima::PackSection* m : pack->find_all(anima::matching::kSectionMatchDatabase)) {
    auto db = anima::matching::read_match_database(*m);
    if (!db) return anima::make_error(path + ": " + db.error().message);
    content.match_databases.emplace_back(path + ": MTCH '" + m->name + "'", std::move(db).value());
  }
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

namespace {

// The policies (heading and strike) of a model pack that fit `a`'s character, bound to their
// models.
anima::Result<void> add_controllers(const std::string& path, const anima::Pack& pack,
                                    CharacterAsset& a, bool& used) {
  for (const anima::PackSection* s : pack.find_all(anima::control::kSectionPolicy)) {
    auto desc = anima::control::decode_policy(*s);
    if (!desc) return anima::make_error(path + ": " + desc.error().message);
    auto model = anima::latent::read_latent_model(pack, desc->model);
    if (!model) return anima::make_error(path + ": " + model.error().message);
    if (model->desc().skeleton != a.model->name() ||
        model->joint_count() != a.model->skeleton().joint_count()) {
      continue;
    }
    CharacterAsset::Controller c;
    c.name = s->name;
    c.source = path;
    c.model = std::make_unique<anima::latent::LatentModel>(std::move(model).value());
    const uint64_t fingerprint = desc->model_fingerprint;
    auto policy = anima::control::Policy::create(*c.model, std::move(desc).value(), s->name);
    if (!policy) return anima::make_error(path + ": " + policy.error().message);
    c.policy = std::make_unique<anima::control::Policy>(std::move(policy).value());
    for (size_t i = 0; i < a.latents.size(); ++i) {
      if (a.latents[i]->fingerprint() == fingerprint) c.view = int(i);
    }
    a.controllers.push_back(std::move(c));
    used = true;
  }
  return {};
}

void attach_matching(Content& content, CharacterAsset& a, std::vector<std::string>* notes) {
  const std::string who = a.model->name() + " (" + a.source + ")";
  for (auto& [source, db] : content.match_databases) {
    if (db.desc().skeleton != a.model->name() || !anima::matching::bind_database(*a.model, db)) {
      continue;
    }
    a.matching = std::make_unique<anima::matching::MatchDatabase>(db);
    a.matching_source = source;
    return;
  }
  std::vector<anima::Clip> clips;
  for (const int c : anima::bake::matching::default_match_clips(*a.model)) {
    clips.push_back(a.model->clips()[size_t(c)]);
  }
  std::string why;
  if (clips.empty()) {
    why = "no idle, walk or run roles";
  } else if (std::any_of(clips.begin(), clips.end(),
                         [](const anima::Clip& c) { return !c.has_root_motion(); })) {
    why = "a locomotion clip has no root motion (run anima-bake match-db, which extracts it)";
  } else {
    auto desc = anima::bake::matching::build_match_database(a.model->skeleton(), a.model->name(),
                                                            a.model->name(), clips);
    if (!desc) {
      why = desc.error().message;
    } else if (auto db = anima::matching::MatchDatabase::create(std::move(desc).value()); !db) {
      why = db.error().message;
    } else if (auto bound = anima::matching::bind_database(*a.model, *db); !bound) {
      why = bound.error().message;
    } else {
      a.matching_source = "built at load from " + std::to_string(clips.size()) + " clips (" +
                          std::to_string(db->entry_count()) + " entries)";
      a.matching = std::make_unique<anima::matching::MatchDatabase>(std::move(db).value());
      return;
    }
  }
  if (notes) notes->push_back(who + ": no motion-matching database: " + why);
}

}  // namespace

anima::Result<void> finish_content(Content& content, std::vector<std::string>* notes) {
  for (auto& [path, bytes] : content.latent_packs) {
    auto pack = anima::Pack::open(bytes);
    if (!pack) return anima::make_error(path + ": " + pack.error().message);
    bool used = false;
    for (CharacterAsset& a : content.characters) {
      std::string error;
      auto views = LatentView::open_all(*pack, *a.model, error);
      if (!error.empty()) return anima::make_error(path + ": " + error);
      used = used || !views.empty();
      // A policy pack repeats its model's LATM section: one view per model.
      for (auto& v : views) {
        const bool known = std::any_of(a.latents.begin(), a.latents.end(), [&](const auto& o) {
          return o->fingerprint() == v->fingerprint();
        });
        if (!known) a.latents.push_back(std::move(v));
      }
      if (auto r = add_controllers(path, *pack, a, used); !r) return r;
    }
    if (!used) {
      return anima::make_error(path +
                               ": its latent model fits no loaded character (skeleton name "
                               "and joint count must match a character pack)");
    }
  }
  content.latent_packs.clear();
  for (CharacterAsset& a : content.characters) {
    if (a.source == "builtin") continue;
    attach_matching(content, a, notes);
    if (notes && a.model->clip_for(anima::ClipRole::kWalk) >= 0 && !a.locomotion().walk) {
      notes->push_back(a.model->name() + " (" + a.source +
                       "): no walk policy in the packs (anima-bake policy, or the default "
                       "content's walk_policy.anpk): the latent controller is unavailable");
    }
  }
  content.match_databases.clear();
  return {};
}

LocomotionAssets CharacterAsset::locomotion() const {
  LocomotionAssets l;
  const anima::control::Policy* first = nullptr;
  for (const Controller& c : controllers) {
    const std::string_view n = c.name;
    if (c.policy->desc().task == anima::control::TaskKind::kStrike) {
      if (n.starts_with("kick")) {
        if (!l.kick) l.kick = c.policy.get();
      } else if (!l.punch) {
        l.punch = c.policy.get();
      }
    } else if (n.starts_with("run")) {
      if (!l.run) l.run = c.policy.get();
    } else {
      if (!first) first = c.policy.get();
      if (!l.walk && n.starts_with("walk")) l.walk = c.policy.get();
    }
  }
  if (!l.walk) l.walk = first;
  l.matching = matching.get();
  return l;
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
