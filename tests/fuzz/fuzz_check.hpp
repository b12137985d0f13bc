// What a fuzz target does when a property fails that no sanitizer would see (an exception of
// an undocumented kind, an error code outside the documented set): print it and abort, so
// libFuzzer saves the input as a crash and the replay test fails.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <initializer_list>
#include <string>

namespace gaitopt::fuzz {

[[noreturn]] inline void fail(const std::string& what) {
  std::fprintf(stderr, "fuzz property failed: %s\n", what.c_str());
  std::fflush(stderr);
  std::abort();
}

inline void check(bool ok, const std::string& what) {
  if (!ok) fail(what);
}

// `code` is one of `allowed`.
inline void checkCode(const std::string& code, std::initializer_list<const char*> allowed,
                      const std::string& context) {
  for (const char* a : allowed)
    if (code == a) return;
  fail(context + ": undocumented error code \"" + code + "\"");
}

}  // namespace gaitopt::fuzz
