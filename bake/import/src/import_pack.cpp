// Imported assets to and from packs: what `anima-bake import` writes and `anima-bake export`
// reads (SKEL + CLIP + MESH sections sharing one name).
#include <filesystem>

#include "anima/bake/import.h"
#include "anima/bake/pack_writer.h"
#include "anima/core/pack.h"
#include "anima/core/sections.h"

namespace anima::bake {

std::string section_name_from_path(const std::string& path) {
  std::string stem = std::filesystem::path(path).stem().string();
  if (stem.size() > pack_format::kMaxSectionName) stem.resize(pack_format::kMaxSectionName);
  return stem.empty() ? std::string("asset") : stem;
}

Result<std::vector<std::byte>> pack_asset(const ImportedAsset& asset, const std::string& name,
                                          const ClipRoles* roles) {
  if (name.empty() || name.size() > pack_format::kMaxSectionName) {
    return make_error("section name '" + name + "' must be 1 to " +
                      std::to_string(pack_format::kMaxSectionName) + " bytes");
  }
  PackWriter writer;
  if (auto r = writer.add_skeleton(name, asset.skeleton); !r) return r.error();
  if (!asset.clips.empty()) {
    ClipSet set;
    set.name = name;
    set.skeleton = name;
    set.clips = asset.clips;
    if (auto r = writer.add_clip_set(set); !r) return r.error();
  }
  if (asset.mesh) {
    MeshSection mesh;
    mesh.skeleton = name;
    mesh.mesh = *asset.mesh;
    if (auto r = writer.add_mesh(name, mesh); !r) return r.error();
  }
  if (roles) {
    if (roles->clip_set != name && !asset.clips.empty()) {
      return make_error("clip roles name clip set '" + roles->clip_set + "', but the asset's is '" +
                        name + "'");
    }
    if (auto r = writer.add_clip_roles(name, *roles); !r) return r.error();
  }
  return writer.bytes();
}

Result<ImportedAsset> unpack_asset(std::span<const std::byte> bytes, std::string_view source) {
  const std::string src(source);
  auto pack = Pack::open(bytes);
  if (!pack) return make_error(src + ": " + pack.error().message);
  const auto clip_sections = pack->find_all(kSectionClipSet);
  std::string skeleton_name;
  std::vector<ClipSet> sets;
  for (const PackSection* s : clip_sections) {
    auto set = decode_clip_set(*s);
    if (!set) return make_error(src + ": " + set.error().message);
    sets.push_back(std::move(*set));
  }
  if (!sets.empty()) {
    skeleton_name = sets[0].skeleton;
  } else {
    const PackSection* s = pack->find(kSectionSkeleton);
    if (!s) return make_error(src + ": the pack has no skeleton (SKEL) section");
    skeleton_name = s->name;
  }
  const PackSection* skel = pack->find(kSectionSkeleton, skeleton_name);
  if (!skel) {
    return make_error(src + ": clip set '" + sets[0].name + "' names skeleton '" + skeleton_name +
                      "', which the pack does not hold");
  }
  auto skeleton = decode_skeleton(*skel);
  if (!skeleton) return make_error(src + ": " + skeleton.error().message);
  ImportedAsset asset;
  asset.skeleton = std::move(*skeleton);
  for (ClipSet& set : sets) {
    if (set.skeleton != skeleton_name) continue;
    for (Clip& c : set.clips) {
      if (c.joint_count() != asset.skeleton.joint_count()) {
        return make_error(src + ": clip '" + c.name() + "' has " + std::to_string(c.joint_count()) +
                          " joints but skeleton '" + skeleton_name + "' has " +
                          std::to_string(asset.skeleton.joint_count()));
      }
      asset.clips.push_back(std::move(c));
    }
  }
  for (const PackSection* s : pack->find_all(kSectionMesh)) {
    auto mesh = decode_mesh(*s);
    if (!mesh) return make_error(src + ": " + mesh.error().message);
    if (mesh->skeleton != skeleton_name) continue;
    if (auto r = mesh->mesh.validate(asset.skeleton.joint_count()); !r) {
      return make_error(src + ": " + r.error().message);
    }
    asset.mesh = std::move(mesh->mesh);
    break;
  }
  return asset;
}

}  // namespace anima::bake
