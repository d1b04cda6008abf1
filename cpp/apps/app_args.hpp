#pragma once
// The command line of the two apps: a small reader of `--name value` and `--flag` options, each
// declared with its help text (so `--help` lists exactly what is parsed; errors name the option and
// value), and the options both apps share: the scenario, the model, the LCM URL, quiet and version.

#include <cerrno>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "mcbf/scenario/scenario.hpp"
#include "mcbf/version.hpp"

namespace mcbf::apps {

class Args {
 public:
  Args(std::string program, std::string summary) : program_(std::move(program)), summary_(std::move(summary)) {}

  /// Declares `--name VALUE` (name without the dashes) (default "" = unset) or, with flag = true, `--name`.
  void option(const std::string& name, const std::string& metavar, const std::string& help,
              const std::string& fallback = "", bool flag = false) {
    specs_.push_back({"--" + name, metavar, help, fallback, flag});
  }

  /// Parses argv; returns false (and prints the help) for --help. Throws std::invalid_argument on
  /// an unknown option or a missing value.
  bool parse(int argc, char** argv) {
    for (int i = 1; i < argc; ++i) {
      std::string a = argv[i];
      if (a == "-h" || a == "--help") {
        print_help();
        return false;
      }
      std::string value;
      const auto eq = a.find('=');
      if (a.rfind("--", 0) == 0 && eq != std::string::npos) {
        value = a.substr(eq + 1);
        a = a.substr(0, eq);
      }
      const Spec* s = find(a);
      if (s == nullptr) throw std::invalid_argument(a + ": unknown option (see --help)");
      if (s->flag) {
        values_[s->name.substr(2)] = "1";
        continue;
      }
      if (eq == std::string::npos) {
        if (i + 1 >= argc) throw std::invalid_argument(a + ": expected a value (" + s->metavar + ")");
        value = argv[++i];
      }
      values_[s->name.substr(2)] = value;
    }
    return true;
  }

  bool has(const std::string& name) const { return values_.count(name) > 0; }
  bool flag(const std::string& name) const { return has(name); }

  std::string str(const std::string& name) const {
    auto it = values_.find(name);
    if (it != values_.end()) return it->second;
    const Spec* s = find("--" + name);
    return s ? s->fallback : std::string();
  }

  double number(const std::string& name) const {
    const std::string v = str(name);
    char* end = nullptr;
    errno = 0;
    const double d = std::strtod(v.c_str(), &end);
    if (v.empty() || end == v.c_str() || *end != '\0' || errno != 0)
      throw std::invalid_argument("--" + name + " = '" + v + "': expected a number");
    return d;
  }

  int64_t integer(const std::string& name) const {
    const std::string v = str(name);
    char* end = nullptr;
    errno = 0;
    const long long d = std::strtoll(v.c_str(), &end, 10);
    if (v.empty() || end == v.c_str() || *end != '\0' || errno != 0)
      throw std::invalid_argument("--" + name + " = '" + v + "': expected an integer");
    return d;
  }

  void print_help() const {
    std::printf("usage: %s [options]\n\n%s\n\noptions:\n", program_.c_str(), summary_.c_str());
    for (const Spec& s : specs_) {
      std::string left = "  " + s.name + (s.flag ? "" : " " + s.metavar);
      if (left.size() < 30) left.resize(30, ' ');
      else left += "\n" + std::string(30, ' ');
      std::printf("%s%s%s\n", left.c_str(), s.help.c_str(),
                  s.fallback.empty() ? "" : (" (default: " + s.fallback + ")").c_str());
    }
    std::printf("  -h, --help                  this text\n");
  }

 private:
  struct Spec {
    std::string name, metavar, help, fallback;
    bool flag;
  };
  const Spec* find(const std::string& dashed) const {
    for (const Spec& s : specs_)
      if (s.name == dashed) return &s;
    return nullptr;
  }
  std::string program_, summary_;
  std::vector<Spec> specs_;
  std::map<std::string, std::string> values_;
};

/// Declares the options both apps take: --scenario, --model and --lcm-url (call first, so that they
/// lead the help), --quiet and --version (declare_trailing_options, last).
inline void declare_leading_options(Args& args) {
  args.option("scenario", "NAME|PATH", "a shipped scenario (e.g. turn90) or a scenario TOML file (required)");
  args.option("model", "msttr|ssttr", "vehicle model (default: the scenario's)");
  args.option("lcm-url", "URL", "LCM URL (default: $LCM_DEFAULT_URL, else LCM's default)");
}
inline void declare_trailing_options(Args& args) {
  args.option("quiet", "", "no log lines on stderr", "", true);
  args.option("version", "", "print the version and exit", "", true);
}

/// What the shared options say.
struct CommonOptions {
  Scenario scenario;  ///< loaded, with --model applied
  std::string url;    ///< "" = $LCM_DEFAULT_URL, else LCM's default
  bool quiet = false;
};

/// Parses argv and reads the shared options; false when there is nothing to run (--help or
/// --version, printed). Throws std::invalid_argument naming the option (a ScenarioError naming the
/// file and key) for a bad value.
inline bool parse_common(Args& args, int argc, char** argv, const char* program, CommonOptions& out) {
  if (!args.parse(argc, argv)) return false;
  if (args.flag("version")) {
    std::printf("%s %s\n", program, version());
    return false;
  }
  if (!args.has("scenario")) throw std::invalid_argument("--scenario PATH is required (see --help)");
  out.scenario = load_scenario(args.str("scenario"));
  if (args.has("model") && !from_string(args.str("model"), out.scenario.model))
    throw std::invalid_argument("--model = '" + args.str("model") + "': expected msttr or ssttr");
  out.url = args.str("lcm-url");
  out.quiet = args.flag("quiet");
  return true;
}

/// SIGINT and SIGTERM call `handler` (which sets the flag the app's loop watches).
inline void on_stop_signals(void (*handler)(int)) {
  struct sigaction sa {};
  sa.sa_handler = handler;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

}  // namespace mcbf::apps
