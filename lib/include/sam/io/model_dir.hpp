// Where the tools find their bundled models: models/ in the source tree, share/sam/models in an
// installed tree. No LibTorch: sam-nav's GLN files are found the same way as sam-read's .pt files.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace sam::io {

// The folders searched for a bundled model file, in order:
//  1. $SAM_MODEL_DIR, when set and not empty;
//  2. <folder of the running executable>/../share/sam/models (the installed layout, the running
//     executable read from /proc/self/exe, so a prefix copied or unpacked elsewhere finds its own
//     models, never the ones of the tree it was built from);
//  3. the source tree's models/, only while the running executable lies inside the build tree
//     that compiled this library (the tools and tests run from build/).
std::vector<std::filesystem::path> model_search_path();

// dir/name for the first dir of dirs that holds a regular file `name`. Throws IoError naming the
// file and every folder looked in, in order: "no bundled model X (looked in A, B)".
std::string find_model_file(const std::string& name, const std::vector<std::filesystem::path>& dirs);

// The same over model_search_path(); the message also says when $SAM_MODEL_DIR is not set.
std::string find_model_file(const std::string& name);

}  // namespace sam::io
