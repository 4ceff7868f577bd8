#ifndef RBPLAN_CORE_UTIL_COMMAND_LINE_H_
#define RBPLAN_CORE_UTIL_COMMAND_LINE_H_

// One spelling rule for every rbplan program: flag names may be written with
// dashes (--max-sessions, as the docs do) or underscores (--max_sessions, the
// C identifier absl flags are defined with). Pure string work: the caller
// hands the result to absl::ParseCommandLine.

#include <string>
#include <vector>

namespace rbplan {

// argv as strings, with every '-' in the name of a "--name" or "--name=value"
// argument turned into '_'. Values (after the first '='), single-dash
// arguments, positional arguments, argv[0] and everything after a bare "--"
// are kept as they are.
std::vector<std::string> WithUnderscoreFlagNames(int argc, const char* const* argv);

// Makes --help and --helpshort list the program's own flags, i.e. every flag
// not defined inside absl (--helpfull adds absl's). absl's default keeps only
// flags defined in a file named after the program ("rbplan-server.cc"),
// which none of ours is, and so printed "No flags matched". Also makes
// --version print "<program> <project version>" (core/version/version.h).
// Call before absl::ParseCommandLine.
void ListOwnFlagsInHelp();

// WithUnderscoreFlagNames as an (argc, argv) pair that absl::ParseCommandLine
// takes:
//   rbplan::UnderscoreFlagArgv args(argc, argv);
//   absl::ParseCommandLine(args.argc(), args.argv());
// The positional arguments ParseCommandLine returns point into this object,
// so it must outlive them.
class UnderscoreFlagArgv {
 public:
  UnderscoreFlagArgv(int argc, const char* const* argv);

  UnderscoreFlagArgv(const UnderscoreFlagArgv&) = delete;
  UnderscoreFlagArgv& operator=(const UnderscoreFlagArgv&) = delete;

  int argc() const { return static_cast<int>(args_.size()); }
  // argc() pointers, then a null one, as in main's argv.
  char** argv() { return pointers_.data(); }

 private:
  std::vector<std::string> args_;
  std::vector<char*> pointers_;
};

}  // namespace rbplan

#endif  // RBPLAN_CORE_UTIL_COMMAND_LINE_H_
