// slp/plugin.h — problems in shared libraries, loaded at run time.
//
// A plug-in is a shared library (CMake: add_library(name MODULE ...)) that
// exports two C functions:
//
//     extern "C" slp::Problem* slp_create_problem(int argc,
//                                                 const char* const* argv);
//     extern "C" void slp_destroy_problem(slp::Problem* problem);
//
// and optionally
//
//     extern "C" int slp_plugin_abi_version();    // returns SLP_PLUGIN_ABI_VERSION
//     extern "C" const char* slp_plugin_last_error();  // why create returned null
//
// slp_create_problem receives the plug-in's own arguments (argv[0] is the
// library path, like a program name) and returns a new problem, or nullptr
// on error. slp_destroy_problem deletes it (so the problem is freed by the
// library that allocated it). Neither may let an exception escape.
//
// The easiest way to get all four right is the macro, in one .cpp file:
//
//     #include "slp/plugin.h"
//     class MyProblem : public slp::Problem { ... };
//     SLP_DEFINE_PLUGIN(MyProblem)   // constructs MyProblem(argc, argv)
//                                    // or MyProblem() if that is all it has
//
// Load one with slp::LoadPlugin (or `slp --plugin lib.so --plugin-args "..."`).
// The plug-in must be built against the same slp headers (the Problem
// vtable layout is the interface) with the same compiler ABI;
// slp_plugin_abi_version guards against mixing header versions.
//
// See docs/plugins.md for a walk-through.
#pragma once

#include <exception>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "slp/problem.h"

/// Bumped whenever slp::Problem's virtual interface changes.
#define SLP_PLUGIN_ABI_VERSION 2  // 2: Problem::lower_bound_is_open

#if defined(_WIN32)
#define SLP_PLUGIN_EXPORT extern "C" __declspec(dllexport)
#else
#define SLP_PLUGIN_EXPORT extern "C" __attribute__((visibility("default")))
#endif

/// Entry point names, for dlsym.
#define SLP_PLUGIN_CREATE_SYMBOL "slp_create_problem"
#define SLP_PLUGIN_DESTROY_SYMBOL "slp_destroy_problem"
#define SLP_PLUGIN_VERSION_SYMBOL "slp_plugin_abi_version"
#define SLP_PLUGIN_ERROR_SYMBOL "slp_plugin_last_error"

extern "C" {
using slp_create_problem_fn = slp::Problem* (*)(int argc, const char* const* argv);
using slp_destroy_problem_fn = void (*)(slp::Problem* problem);
using slp_plugin_abi_version_fn = int (*)();
using slp_plugin_last_error_fn = const char* (*)();
}

namespace slp {

/// Raised by LoadPlugin: missing file, not a shared library, missing entry
/// point, ABI mismatch, or the plug-in's create function failing.
class PluginError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A loaded plug-in and the problem it created. Move-only; destroying it
/// destroys the problem (through the plug-in) and then unloads the library.
class LoadedPlugin {
 public:
  LoadedPlugin() = default;
  LoadedPlugin(LoadedPlugin&& other) noexcept;
  LoadedPlugin& operator=(LoadedPlugin&& other) noexcept;
  LoadedPlugin(const LoadedPlugin&) = delete;
  LoadedPlugin& operator=(const LoadedPlugin&) = delete;
  ~LoadedPlugin();

  [[nodiscard]] bool loaded() const { return problem_ != nullptr; }
  [[nodiscard]] Problem& problem() const { return *problem_; }
  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  friend LoadedPlugin LoadPlugin(const std::string& path,
                                 const std::vector<std::string>& args);
  void Reset();
  void* handle_ = nullptr;
  Problem* problem_ = nullptr;
  slp_destroy_problem_fn destroy_ = nullptr;
  std::string path_;
};

/// dlopen()s `path`, checks the entry points and calls slp_create_problem
/// with argv = {path, args...}. Throws PluginError with a clear message
/// (file missing, dlopen's error, which symbol is missing, the plug-in's
/// last error) on failure.
[[nodiscard]] LoadedPlugin LoadPlugin(const std::string& path,
                                      const std::vector<std::string>& args = {});

/// Splits a --plugin-args string on white space, honouring '...' and "..."
/// quotes and backslash escapes.
[[nodiscard]] std::vector<std::string> SplitPluginArgs(const std::string& text);

namespace plugin_detail {
/// Storage for slp_plugin_last_error in plug-ins using SLP_DEFINE_PLUGIN.
inline std::string& LastError() {
  static std::string error;
  return error;
}
template <class P>
Problem* Create(int argc, const char* const* argv) {
  try {
    LastError().clear();
    if constexpr (std::is_constructible_v<P, int, const char* const*>) {
      return new P(argc, argv);
    } else {
      static_assert(std::is_default_constructible_v<P>,
                    "SLP_DEFINE_PLUGIN needs P(int, const char* const*) or P()");
      (void)argc;
      (void)argv;
      return new P();
    }
  } catch (const std::exception& e) {
    LastError() = e.what();
  } catch (...) {
    LastError() = "unknown exception";
  }
  return nullptr;
}
}  // namespace plugin_detail

}  // namespace slp

/// Defines the plug-in entry points for problem class P (see above).
#define SLP_DEFINE_PLUGIN(P)                                                   \
  SLP_PLUGIN_EXPORT slp::Problem* slp_create_problem(int argc,                 \
                                                     const char* const* argv) { \
    return slp::plugin_detail::Create<P>(argc, argv);                          \
  }                                                                            \
  SLP_PLUGIN_EXPORT void slp_destroy_problem(slp::Problem* problem) {          \
    delete problem;                                                            \
  }                                                                            \
  SLP_PLUGIN_EXPORT int slp_plugin_abi_version() { return SLP_PLUGIN_ABI_VERSION; } \
  SLP_PLUGIN_EXPORT const char* slp_plugin_last_error() {                      \
    return slp::plugin_detail::LastError().c_str();                            \
  }
