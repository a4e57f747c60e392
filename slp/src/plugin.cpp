// plugin.cpp — LoadPlugin through dlopen/dlsym.
#include "slp/plugin.h"

#include <dlfcn.h>

#include <filesystem>
#include <system_error>
#include <utility>

namespace slp {

LoadedPlugin::LoadedPlugin(LoadedPlugin&& other) noexcept
    : handle_(std::exchange(other.handle_, nullptr)),
      problem_(std::exchange(other.problem_, nullptr)),
      destroy_(std::exchange(other.destroy_, nullptr)),
      path_(std::move(other.path_)) {}

LoadedPlugin& LoadedPlugin::operator=(LoadedPlugin&& other) noexcept {
  if (this != &other) {
    Reset();
    handle_ = std::exchange(other.handle_, nullptr);
    problem_ = std::exchange(other.problem_, nullptr);
    destroy_ = std::exchange(other.destroy_, nullptr);
    path_ = std::move(other.path_);
  }
  return *this;
}

LoadedPlugin::~LoadedPlugin() { Reset(); }

void LoadedPlugin::Reset() {
  if (problem_ != nullptr && destroy_ != nullptr) destroy_(problem_);
  problem_ = nullptr;
  destroy_ = nullptr;
  if (handle_ != nullptr) dlclose(handle_);
  handle_ = nullptr;
}

namespace {

std::string DlError() {
  const char* e = dlerror();
  return e != nullptr ? e : "unknown dlopen error";
}

template <class Fn>
Fn Symbol(void* handle, const char* name) {
  dlerror();  // clear
  void* sym = dlsym(handle, name);
  return reinterpret_cast<Fn>(sym);
}

}  // namespace

LoadedPlugin LoadPlugin(const std::string& path, const std::vector<std::string>& args) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (path.empty()) throw PluginError("plug-in path is empty");
  if (!fs::exists(path, ec)) throw PluginError("plug-in " + path + ": no such file");
  if (!fs::is_regular_file(path, ec)) {
    throw PluginError("plug-in " + path + ": not a regular file");
  }
  // A bare file name would make dlopen search the library path instead.
  std::string open_path = path.find('/') == std::string::npos ? "./" + path : path;

  LoadedPlugin plugin;
  plugin.path_ = path;
  dlerror();
  plugin.handle_ = dlopen(open_path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (plugin.handle_ == nullptr) {
    throw PluginError("plug-in " + path + ": cannot load: " + DlError());
  }
  auto create = Symbol<slp_create_problem_fn>(plugin.handle_, SLP_PLUGIN_CREATE_SYMBOL);
  if (create == nullptr) {
    throw PluginError("plug-in " + path + " has no entry point " SLP_PLUGIN_CREATE_SYMBOL
                      " (declare it extern \"C\" or use SLP_DEFINE_PLUGIN; see "
                      "slp/plugin.h)");
  }
  auto destroy = Symbol<slp_destroy_problem_fn>(plugin.handle_, SLP_PLUGIN_DESTROY_SYMBOL);
  if (destroy == nullptr) {
    throw PluginError("plug-in " + path + " has no entry point " SLP_PLUGIN_DESTROY_SYMBOL
                      " (declare it extern \"C\" or use SLP_DEFINE_PLUGIN; see "
                      "slp/plugin.h)");
  }
  if (auto version = Symbol<slp_plugin_abi_version_fn>(plugin.handle_,
                                                       SLP_PLUGIN_VERSION_SYMBOL)) {
    const int v = version();
    if (v != SLP_PLUGIN_ABI_VERSION) {
      throw PluginError("plug-in " + path + " was built for plug-in ABI version " +
                        std::to_string(v) + ", this program needs version " +
                        std::to_string(SLP_PLUGIN_ABI_VERSION) + ": rebuild it");
    }
  }
  auto last_error = Symbol<slp_plugin_last_error_fn>(plugin.handle_, SLP_PLUGIN_ERROR_SYMBOL);

  std::vector<const char*> argv;
  argv.reserve(args.size() + 2);
  argv.push_back(path.c_str());
  for (const std::string& a : args) argv.push_back(a.c_str());
  argv.push_back(nullptr);
  Problem* problem = nullptr;
  try {
    problem = create(static_cast<int>(args.size() + 1), argv.data());
  } catch (const std::exception& e) {
    throw PluginError("plug-in " + path + ": " SLP_PLUGIN_CREATE_SYMBOL " threw: " + e.what());
  } catch (...) {
    throw PluginError("plug-in " + path + ": " SLP_PLUGIN_CREATE_SYMBOL " threw");
  }
  if (problem == nullptr) {
    std::string why;
    if (last_error != nullptr) {
      if (const char* s = last_error(); s != nullptr) why = s;
    }
    throw PluginError("plug-in " + path + ": " SLP_PLUGIN_CREATE_SYMBOL " returned no problem" +
                      (why.empty() ? std::string() : ": " + why));
  }
  plugin.problem_ = problem;
  plugin.destroy_ = destroy;
  return plugin;
}

std::vector<std::string> SplitPluginArgs(const std::string& text) {
  std::vector<std::string> out;
  std::string current;
  bool have = false;
  char quote = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quote != 0) {
      if (c == quote) {
        quote = 0;
      } else if (c == '\\' && quote == '"' && i + 1 < text.size()) {
        current += text[++i];
      } else {
        current += c;
      }
    } else if (c == '\'' || c == '"') {
      quote = c;
      have = true;
    } else if (c == '\\' && i + 1 < text.size()) {
      current += text[++i];
      have = true;
    } else if (c == ' ' || c == '\t' || c == '\n') {
      if (have) out.push_back(current);
      current.clear();
      have = false;
    } else {
      current += c;
      have = true;
    }
  }
  if (quote != 0) throw std::invalid_argument("unterminated quote in plug-in arguments");
  if (have) out.push_back(current);
  return out;
}

}  // namespace slp
