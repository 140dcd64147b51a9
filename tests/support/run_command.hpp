#pragma once
// Runs the built `navee` binary the way a user does (through a shell) and captures its output.

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <sys/wait.h>
#include <vector>

namespace navee::test {

struct CommandResult {
  int exit_code = -1;
  std::string out;  // stdout (and stderr unless dropped)
};

inline std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (const char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

inline std::filesystem::path navee_binary() { return std::filesystem::path(NAVEE_BINARY_DIR) / "bin" / "navee"; }

enum class Stderr { Merge, Drop };

// Any program, its arguments each quoted for the shell.
inline CommandResult run_program(const std::filesystem::path& program, const std::vector<std::string>& args,
                                 Stderr err = Stderr::Merge) {
  std::string command = shell_quote(program.string());
  for (const auto& a : args) command += ' ' + shell_quote(a);
  command += err == Stderr::Merge ? " 2>&1" : " 2>/dev/null";
  CommandResult run;
  std::FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) {
    ADD_FAILURE() << "popen failed for " << command;
    return run;
  }
  char buffer[4096];
  size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof(buffer), pipe)) > 0) run.out.append(buffer, n);
  const int status = ::pclose(pipe);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return run;
}

inline CommandResult run_navee(const std::vector<std::string>& args, Stderr err = Stderr::Merge) {
  return run_program(navee_binary(), args, err);
}

// Whether a command's output (or any text) contains `part`.
inline bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

}  // namespace navee::test

// Fails the current test when bin/navee is not built.
#define NAVEE_REQUIRE_BINARY()                                                                        \
  ASSERT_TRUE(std::filesystem::exists(::navee::test::navee_binary()))                                 \
      << ::navee::test::navee_binary() << " is missing: build the navee command (target navee_cli) before this test"
