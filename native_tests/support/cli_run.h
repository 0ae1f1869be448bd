// native_tests/support/cli_run.h — runs the real `rigstream` binary (RIGSTREAM_CLI_PATH) in a
// shell with its stdout and stderr captured in files, for the CLI contract tests; or in the
// background (CliProcess), for commands that keep running.
#pragma once

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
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

// `rigstream ARGS...` running in the background (for --watch), its stdout and stderr going to
// files in `dir`. A process still running when the object goes is killed, so a failing test
// never leaves one behind.
class CliProcess {
 public:
  CliProcess(const CliTempDir& dir, const std::vector<std::string>& args)
      : out_file_(dir.file("bg.stdout")), err_file_(dir.file("bg.stderr")) {
    argv_text_.push_back(RIGSTREAM_CLI_PATH);
    argv_text_.insert(argv_text_.end(), args.begin(), args.end());
    for (const std::string& a : argv_text_) argv_.push_back(const_cast<char*>(a.c_str()));
    argv_.push_back(nullptr);
    pid_ = fork();  // the child only makes system calls until exec: no allocation after fork
    if (pid_ < 0) throw std::runtime_error("fork failed");
    if (pid_ == 0) exec_child();
  }
  ~CliProcess() {
    if (running()) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  CliProcess(const CliProcess&) = delete;
  CliProcess& operator=(const CliProcess&) = delete;

  void signal(int sig) const {
    if (pid_ > 0 && status_ == kRunning) kill(pid_, sig);
  }

  // Waits up to `timeout` for the process to end; its exit status, or -1 (still running, or
  // ended by a signal).
  int wait(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (status_ == kRunning) {
      int raw = 0;
      const pid_t done = waitpid(pid_, &raw, WNOHANG);
      if (done == pid_) {
        status_ = WIFEXITED(raw) ? WEXITSTATUS(raw) : kKilled;
        break;
      }
      if (std::chrono::steady_clock::now() >= deadline) return -1;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return status_ == kKilled ? -1 : status_;
  }

  bool running() {
    wait(std::chrono::milliseconds(0));
    return status_ == kRunning;
  }
  std::string out() const { return cli_read_file(out_file_); }
  std::string err() const { return cli_read_file(err_file_); }

 private:
  static constexpr int kRunning = -2, kKilled = -3;

  [[noreturn]] void exec_child() const {
    const int out = open(out_file_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err = open(err_file_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int in = open("/dev/null", O_RDONLY);
    if (out < 0 || err < 0 || in < 0) _exit(127);
    dup2(in, 0);
    dup2(out, 1);
    dup2(err, 2);
    execv(argv_[0], argv_.data());
    _exit(127);
  }

  std::string out_file_, err_file_;
  std::vector<std::string> argv_text_;
  std::vector<char*> argv_;
  pid_t pid_ = -1;
  int status_ = kRunning;
};

// Polls `condition` every 10 ms until it holds or `timeout` passes; returns its last value.
template <class Condition>
bool eventually(Condition condition, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    if (condition()) return true;
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

}  // namespace rigstream_test
