// anima-bake author NAME -o OUT.anpk [--role ROLE=CLIP]...: builds an authored character
// (content/humanoid) and writes its skeleton (SKEL NAME), clip set (CLIP NAME, every clip), skinned
// mesh (MESH NAME) and, with --role, its clip roles (ROLE NAME; anima/bake/clip_roles.h).
// Deterministic: the same build writes the same bytes. Unknown NAME: one-line error, exit 1.
#include <CLI/CLI.hpp>
#include <memory>

#include "anima/bake/clip_roles.h"
#include "anima/bake/pack_writer.h"
#include "anima/content/humanoid.h"
#include "commands.h"

namespace anima::tools {
namespace {
struct AuthorArgs {
  std::string name;
  std::string output;
  std::vector<std::string> roles;  // ROLE=CLIP
};

Result<void> write_character(const content::AuthoredCharacter& c, const std::string& path,
                             const std::vector<std::string>& role_args) {
  bake::PackWriter writer;
  if (auto ok = writer.add_skeleton(c.name, c.skeleton); !ok) return ok;
  ClipSet clips;
  clips.name = c.name;
  clips.skeleton = c.name;
  clips.clips = c.clips;
  if (auto ok = writer.add_clip_set(clips); !ok) return ok;
  MeshSection mesh;
  mesh.skeleton = c.name;
  mesh.mesh = c.mesh;
  if (auto ok = writer.add_mesh(c.name, mesh); !ok) return ok;
  if (!role_args.empty()) {
    std::vector<std::string> names;
    for (const Clip& clip : c.clips) names.push_back(clip.name());
    auto roles = bake::parse_role_args(role_args, c.name, names);
    if (!roles) return roles.error();
    if (auto ok = writer.add_clip_roles(c.name, *roles); !ok) return ok;
  }
  return writer.write_file(path);
}
}  // namespace

void register_author(CLI::App& app) {
  auto args = std::make_shared<AuthorArgs>();
  std::string names;
  for (const std::string& n : content::authored_character_names()) names += (names.empty() ? "" : ", ") + n;
  auto* cmd = app.add_subcommand("author", "Build an authored character (" + names + ") into a pack");
  cmd->add_option("name", args->name, "Character to build (" + names + ")")->required();
  cmd->add_option("-o,--output", args->output, "Pack file to write")->required();
  cmd->add_option("--role", args->roles,
                  "ROLE=CLIP: what a clip is for (repeatable; writes a ROLE section)")
      ->allow_extra_args(false);
  cmd->callback([args] {
    auto character = content::author_character(args->name);
    if (!character) {
      fail("author", character.error().message);
      return;
    }
    if (auto ok = character->mesh.validate(character->skeleton.joint_count()); !ok) {
      fail("author", args->name + ": " + ok.error().message);
      return;
    }
    if (auto ok = write_character(*character, args->output, args->roles); !ok) {
      fail("author", args->output + ": " + ok.error().message);
    }
  });
}
}  // namespace anima::tools
