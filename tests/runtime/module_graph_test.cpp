// The build states the architecture (docs/architecture.md): each module's library links exactly
// the visnav modules its sources and public headers include, the runtime includes no system's
// header, and no perception, controller or estimator class is defined in the runtime or a
// system's folder (they belong in their modules, with unit tests there).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;
const fs::path kRoot = VISNAV_SOURCE_DIR;

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<fs::path> sources(const fs::path& dir) {
  std::vector<fs::path> out;
  if (!fs::exists(dir)) return out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const auto ext = e.path().extension();
    if (ext == ".cpp" || ext == ".hpp") out.push_back(e.path());
  }
  return out;
}

/// visnav_module(NAME ... DEPS ...) of CMakeLists.txt: module -> the visnav modules it links.
std::map<std::string, std::set<std::string>> declared_links() {
  const std::string cmake = read(kRoot / "CMakeLists.txt");
  std::map<std::string, std::set<std::string>> links;
  const std::regex call(R"(visnav_module\((\w+)([^)]*)\))");
  const std::regex dep(R"(visnav::(\w+))");
  for (auto it = std::sregex_iterator(cmake.begin(), cmake.end(), call);
       it != std::sregex_iterator(); ++it) {
    const std::string args = (*it)[2];
    auto& l = links[(*it)[1]];
    for (auto d = std::sregex_iterator(args.begin(), args.end(), dep); d != std::sregex_iterator();
         ++d)
      l.insert((*d)[1]);
  }
  return links;
}

/// The visnav modules that `files` include, but `self`.
std::set<std::string> included_modules(const std::vector<fs::path>& files,
                                       const std::string& self) {
  const std::regex inc(R"rx(#include "visnav/(\w+)/)rx");
  std::set<std::string> out;
  for (const auto& f : files) {
    const std::string text = read(f);
    for (auto it = std::sregex_iterator(text.begin(), text.end(), inc);
         it != std::sregex_iterator(); ++it)
      if ((*it)[1] != self) out.insert((*it)[1]);
  }
  return out;
}

TEST(ModuleGraph, EachModuleLinksExactlyTheModulesItIncludes) {
  const auto links = declared_links();
  ASSERT_GE(links.size(), 13u);
  for (const auto& [module, linked] : links) {
    std::vector<fs::path> files = sources(kRoot / "src" / module);
    for (const auto& h : sources(kRoot / "include" / "visnav" / module)) files.push_back(h);
    if (module == "runtime")
      for (const auto& s : sources(kRoot / "systems")) files.push_back(s);
    ASSERT_FALSE(files.empty()) << module;
    std::set<std::string> included = included_modules(files, module);
    // The systems' tests include what the tests need, not what the library links.
    EXPECT_EQ(linked, included) << "module " << module
                                << ": the DEPS of visnav_module() in CMakeLists.txt differ from "
                                   "the modules its files include";
  }
}

TEST(ModuleGraph, TheRuntimeIncludesNoSystem) {
  for (const auto& f : sources(kRoot / "src" / "runtime"))
    EXPECT_EQ(read(f).find("#include \"systems/"), std::string::npos) << f;
  for (const auto& f : sources(kRoot / "include" / "visnav" / "runtime"))
    EXPECT_EQ(read(f).find("#include \"systems/"), std::string::npos) << f;
}

TEST(ModuleGraph, NoAlgorithmClassInTheRuntimeOrASystemFolder) {
  const std::regex algorithm(
      R"(class\s+\w+\s*(final\s*)?:\s*public\s+(vision::Perception|Perception|control::Controller|Controller)\b)");
  std::vector<fs::path> files = sources(kRoot / "src" / "runtime");
  for (const auto& f : sources(kRoot / "include" / "visnav" / "runtime")) files.push_back(f);
  for (const auto& f : sources(kRoot / "systems"))
    if (f.string().find("_test.cpp") == std::string::npos) files.push_back(f);
  for (const auto& f : files) {
    const std::string text = read(f);
    EXPECT_FALSE(std::regex_search(text, algorithm))
        << f << " defines a perception or controller: it belongs in its module";
  }
}

}  // namespace
