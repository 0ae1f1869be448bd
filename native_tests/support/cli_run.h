// native_tests/support/cli_run.h — runs the real `rigstream` binary (RIGSTREAM_CLI_PATH) in a
// shell with its stdout and stderr captured in files, for the CLI contract tests.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace rigstream_test {

// A private temporary folder, removed with everything in it when the object goes.
class CliTempDir {
 public:
  CliTempDir() {
    const char* base = std::getenv("TMPDIR");
    std::string pattern = std::string(base && *base ? base : "/tmp") + "/rigstream-test-XXXXXX";
    std::vector<char> buffer(pattern.begin(), pattern.end());
    buffer.push_back('\0');
    if (mkdtemp(buffer.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = buffer.data();
  }
  ~CliTempDir() { std::system(("rm -rf '" + path_ + "'").c_str()); }
  CliTempDir(const CliTempDir&) = delete;
  CliTempDir& operator=(const CliTempDir&) = delete;

  const std::string& path() const { return path_; }
  std::string file(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

inline void cli_write_file(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path);
}

inline std::string cli_read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// Single-quotes `arg` for /bin/sh.
inline std::string cli_quote(const std::string& arg) {
  std::string out = "'";
  for (char c : arg) {
    if (c == '\'') out += "'\\''";
    else out += c;
  }
  return out + "'";
}

struct CliResult {
  int status = -1;  // exit status; -1 if the process did not exit normally (a crash)
  std::string out, err;

  // The lines of stderr (without their newlines).
  std::vector<std::string> err_lines() const {
    std::vector<std::string> lines;
    std::istringstream in(err);
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    return lines;
  }
};

// Runs `rigstream ARGS...` with stdin from `stdin_file` (or /dev/null).
inline CliResult run_cli(const CliTempDir& dir, const std::vector<std::string>& args,
                         const std::string& stdin_file = "/dev/null") {
  std::string command = cli_quote(RIGSTREAM_CLI_PATH);
  for (const std::string& arg : args) command += " " + cli_quote(arg);
  const std::string out_file = dir.file("cli.stdout"), err_file = dir.file("cli.stderr");
  command += " <" + cli_quote(stdin_file) + " >" + cli_quote(out_file) + " 2>" + cli_quote(err_file);
  const int raw = std::system(command.c_str());
  CliResult result;
  // The shell reports a child killed by a signal as 128 + signal.
  if (raw != -1 && WIFEXITED(raw) && WEXITSTATUS(raw) < 128) result.status = WEXITSTATUS(raw);
  result.out = cli_read_file(out_file);
  result.err = cli_read_file(err_file);
  return result;
}

}  // namespace rigstream_test
