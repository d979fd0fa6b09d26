#include "settings.hpp"

#include <algorithm>

namespace cmlarm::py_bind {

std::string quoted_choices(const std::vector<std::string>& names) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) out += i + 1 == names.size() ? " or " : ", ";
    out += "'" + names[i] + "'";
  }
  return out;
}

namespace {

bool listed(const std::vector<std::string>& names, const std::string& s) {
  return std::find(names.begin(), names.end(), s) != names.end();
}

/// "'metod' (did you mean 'method'?)", by difflib's closest match when there is one.
std::string unknown_setting(const std::string& key, const std::vector<std::string>& names) {
  const py::list close = py::module_::import("difflib").attr("get_close_matches")(key, py::cast(names), 1);
  std::string out = "'" + key + "'";
  if (!close.empty()) out += " (did you mean '" + close[0].cast<std::string>() + "'?)";
  return out;
}

void reject_unknown(const char* cls, const std::vector<std::string>& names, const py::dict& given) {
  std::vector<std::string> bad;
  bool unmatched = false;  // some unknown key without a close name: then list them all
  for (const auto& item : given) {
    const std::string key = py::str(item.first);
    if (listed(names, key)) continue;
    bad.push_back(unknown_setting(key, names));
    unmatched = unmatched || bad.back().find("did you mean") == std::string::npos;
  }
  if (bad.empty()) return;
  std::string what;
  for (const auto& b : bad) what += (what.empty() ? "" : ", ") + b;
  throw py::type_error(std::string(cls) + ": unknown setting" + (bad.size() > 1 ? "s " : " ") + what +
                       (unmatched ? "; the settings are " + quoted_choices(names) : std::string()));
}

}  // namespace

py::dict given_settings(const char* cls, const std::vector<std::string>& names,
                        const std::vector<std::string>& positional, const py::args& args, const py::dict& kwargs) {
  if (args.size() > positional.size())
    throw py::type_error(std::string(cls) + ": " +
                         (positional.empty() ? std::string("takes its settings as keyword arguments only")
                                             : "takes at most " + show(positional.size()) + " positional argument(s) (" +
                                                   quoted_choices(positional) + ")") +
                         ", got " + show(args.size()) + " positional");
  py::dict given;
  for (const auto& item : kwargs) given[item.first] = item.second;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (given.contains(positional[i]))
      throw py::type_error(std::string(cls) + ": setting '" + positional[i] + "' given twice (by position and by keyword)");
    given[py::str(positional[i])] = args[i];
  }
  reject_unknown(cls, names, given);
  return given;
}

}  // namespace cmlarm::py_bind
