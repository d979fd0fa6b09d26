// Tables of settings: the one place a settings struct's members are named for Python.
//
// A settings struct S (FactorizeConfig, PlanConfig, ReachConfig, Segment, ArmSpec) is described by one
// specialization of Settings<S>: its Python name, a docstring, its check (the C++ check_config, or none) and a
// table with one `setting(name, &S::member, doc)` line per member. From that table bind_settings<S> makes
//   the keyword constructor   S(**settings): defaults from a default-constructed S, unknown keywords a TypeError
//                             naming them, then the check;
//   one property per setting  get and set (a set that fails the check leaves the value as it was);
//   to_dict()                 the JSON-able record, keys in table order;
//   __repr__                  S(name=value, ...), which evaluates back to an equal struct;
//   _settings                 ((name, attribute type, argument type, doc, positional), ...), which tests/core/test_stubs.py
//                             holds _core.pyi to.
// An enum's names are a table too (EnumNames<E>): parse_name / name_of read it, and the module exports it as a
// tuple (METHODS, ...). How a member's type crosses the boundary is Convert<M> below, one specialization a type.
#pragma once

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "common.hpp"

namespace cmlarm::py_bind {

// ---- Enum names ------------------------------------------------------------------------------------------

template <class E>
struct EnumName {
  E value;
  const char* name;
};

/// Specialize with `static constexpr const char* python_name` (the module's tuple, e.g. "METHODS") and
/// `static constexpr std::array<EnumName<E>, N> names`, in the enum's declaration order.
template <class E>
struct EnumNames;

/// "'a', 'b' or 'c'".
std::string quoted_choices(const std::vector<std::string>& names);

template <class E>
std::vector<std::string> enum_names() {
  std::vector<std::string> out;
  for (const auto& n : EnumNames<E>::names) out.emplace_back(n.name);
  return out;
}

/// The enum value called s; ValueError "<argument>: is 's'; use 'a', 'b' or 'c'" otherwise.
template <class E>
E parse_name(const std::string& s, const std::string& argument) {
  for (const auto& n : EnumNames<E>::names)
    if (s == n.name) return n.value;
  fail(argument, "is '" + s + "'; use " + quoted_choices(enum_names<E>()));
}

template <class E>
const char* name_of(E e) {
  for (const auto& n : EnumNames<E>::names)
    if (n.value == e) return n.name;
  throw std::logic_error("name_of: an enum value without a name in its EnumNames table");
}

/// Exports EnumNames<E> as the module attribute python_name, a tuple of the names.
template <class E>
void export_names(py::module_& m) {
  m.attr(EnumNames<E>::python_name) = py::tuple(py::cast(enum_names<E>()));
}

// ---- The table -------------------------------------------------------------------------------------------

/// One setting: member `member` of S, called `name` in Python, documented by `doc`.
template <class S, class M>
struct Setting {
  using member_type = M;
  const char* name;
  M S::*member;
  const char* doc;
  Index lo = std::numeric_limits<Index>::min();  ///< integers: the range the binding accepts (the check may narrow it)
  Index hi = std::numeric_limits<Index>::max();
  bool none_is_inf = false;  ///< a double whose infinity Python spells None (and to_dict writes None)
  bool positional = false;   ///< may also be passed positionally, in table order (such settings come first)
  bool axis_names = false;   ///< a 3-vector that may also be named: "x", "y", "z" (or "-x", "-y", "-z")

  constexpr Setting range(Index l, Index h) const {
    Setting s = *this;
    s.lo = l, s.hi = h;
    return s;
  }
  constexpr Setting none_means_infinity() const {
    Setting s = *this;
    s.none_is_inf = true;
    return s;
  }
  constexpr Setting named_axes() const {
    Setting s = *this;
    s.axis_names = true;
    return s;
  }
  constexpr Setting also_positional() const {
    Setting s = *this;
    s.positional = true;
    return s;
  }
};

template <class S, class M>
constexpr Setting<S, M> setting(const char* name, M S::*member, const char* doc) {
  return {name, member, doc};
}

/// Specialize with `static constexpr const char* name, doc`, `static void check(const S&)` and
/// `static constexpr auto table = std::make_tuple(setting(...), ...)`.
template <class S>
struct Settings;

template <class T, class = void>
struct has_settings : std::false_type {};
template <class T>
struct has_settings<T, std::void_t<decltype(Settings<T>::table)>> : std::true_type {};

template <class S, class F>
void for_each_setting(F&& f) {
  std::apply([&](const auto&... s) { (f(s), ...); }, Settings<S>::table);
}

template <class S>
S make_settings(const py::args& args, const py::dict& kwargs);
template <class S>
py::dict settings_dict(const S& c);

// ---- Conversions, one per member type ----------------------------------------------------------------------
// from(o, s): the C++ value of Python object o (errors name s.name); to(v, self, s): the property's value;
// record(v, s): the to_dict value; shown(v, s): what __repr__ prints; type / arg_type(s): the stub's annotations.

/// py::cast<T>(o) with the conversions a pybind11 argument gets, or TypeError "<name>: must be <what>, got <o>".
template <class T>
T cast_setting(py::handle o, const char* name, const std::string& what) {
  try {
    return py::cast<T>(o);
  } catch (const py::cast_error&) {
    throw py::type_error(std::string(name) + ": must be " + what + ", got " + std::string(py::repr(o)));
  }
}

template <class M, class = void>
struct Convert;  // a member of a type without a Convert does not compile

/// Values that cross as themselves (bool, str): the property, the record and the repr are the value.
template <class M>
struct PlainConvert {
  template <class S>
  static py::object to(const M& v, py::handle, const Setting<S, M>&) { return py::cast(v); }
  template <class S>
  static py::object record(const M& v, const Setting<S, M>&) { return py::cast(v); }
  template <class S>
  static py::object shown(const M& v, const Setting<S, M>& s) { return record(v, s); }
  template <class S>
  static std::string arg_type(const Setting<S, M>&) { return Convert<M>::type; }
};

/// Counts and other integers: Python ints and numpy integers in [lo, hi]; a float, str or bool is a
/// ValueError naming the setting (IntArg's rule).
template <>
struct Convert<Index> : PlainConvert<Index> {
  static constexpr const char* type = "int";
  template <class S>
  static Index from(py::handle o, const Setting<S, Index>& s) {
    return to_index(IntArg{py::reinterpret_borrow<py::object>(o)}, s.name, s.lo, s.hi);
  }
};

/// Seeds: integers in 0 .. 2^64 - 1.
template <>
struct Convert<std::uint64_t> : PlainConvert<std::uint64_t> {
  static constexpr const char* type = "int";
  template <class S>
  static std::uint64_t from(py::handle o, const Setting<S, std::uint64_t>& s) {
    return to_seed(IntArg{py::reinterpret_borrow<py::object>(o)}, s.name);
  }
};

template <>
struct Convert<bool> : PlainConvert<bool> {
  static constexpr const char* type = "bool";
  template <class S>
  static bool from(py::handle o, const Setting<S, bool>& s) { return cast_setting<bool>(o, s.name, "a bool"); }
};

template <>
struct Convert<std::string> : PlainConvert<std::string> {
  static constexpr const char* type = "str";
  template <class S>
  static std::string from(py::handle o, const Setting<S, std::string>& s) {
    return cast_setting<std::string>(o, s.name, "a str");
  }
};

/// Reals; with none_is_inf, None in and out stands for infinity (the property still reads inf).
template <>
struct Convert<double> : PlainConvert<double> {
  static constexpr const char* type = "float";
  template <class S>
  static double from(py::handle o, const Setting<S, double>& s) {
    if (s.none_is_inf && o.is_none()) return std::numeric_limits<double>::infinity();
    return cast_setting<double>(o, s.name, s.none_is_inf ? "a float or None" : "a float");
  }
  template <class S>
  static py::object record(double v, const Setting<S, double>& s) {
    if (s.none_is_inf && std::isinf(v) && v > 0) return py::none();
    return py::float_(v);
  }
  template <class S>
  static py::object shown(double v, const Setting<S, double>& s) { return record(v, s); }
  template <class S>
  static std::string arg_type(const Setting<S, double>& s) { return s.none_is_inf ? "Optional[float]" : "float"; }
};

/// Fixed-size real vectors (a base's axis, origin): any sequence of N finite-or-not numbers in (the struct's
/// check judges the values), a tuple out, a list in the record; a 3-vector with axis_names also takes "x", "y",
/// "z" and their negatives.
template <int N>
struct Convert<Eigen::Matrix<double, N, 1>> {
  using V = Eigen::Matrix<double, N, 1>;
  static inline const std::string type = N == 2 ? "Tuple[float, float]" : "Tuple[float, float, float]";
  template <class S>
  static V from(py::handle o, const Setting<S, V>& s) {
    if (s.axis_names && N == 3 && py::isinstance<py::str>(o)) {
      const std::string name = py::cast<std::string>(o);
      const bool negative = !name.empty() && name[0] == '-';
      const std::string key = negative ? name.substr(1) : name;
      if (key != "x" && key != "y" && key != "z")
        throw py::value_error(std::string(s.name) + ": is '" + name + "'; name an axis x, y or z (or -x, -y, -z) or give three numbers");
      V v = V::Zero();
      v(key == "x" ? 0 : key == "y" ? 1 : 2) = negative ? -1.0 : 1.0;
      return v;
    }
    const std::string what = std::to_string(N) + " numbers" + (s.axis_names ? " or an axis name x, y, z" : "");
    if (!py::isinstance<py::sequence>(o) || py::isinstance<py::str>(o))
      throw py::type_error(std::string(s.name) + ": must be " + what + ", got " + std::string(py::repr(o)));
    const auto seq = py::reinterpret_borrow<py::sequence>(o);
    if (static_cast<int>(seq.size()) != N)
      throw py::value_error(std::string(s.name) + ": has " + std::to_string(seq.size()) + " entries; must be " + what);
    V v;
    for (int i = 0; i < N; ++i) v(i) = cast_setting<double>(seq[static_cast<std::size_t>(i)], s.name, what);
    return v;
  }
  template <class S>
  static py::object to(const V& v, py::handle, const Setting<S, V>& s) { return shown(v, s); }
  template <class S>
  static py::object record(const V& v, const Setting<S, V>&) {
    py::list out;
    for (int i = 0; i < N; ++i) out.append(py::float_(v(i)));
    return out;
  }
  template <class S>
  static py::object shown(const V& v, const Setting<S, V>& s) { return py::tuple(record(v, s)); }
  template <class S>
  static std::string arg_type(const Setting<S, V>& s) { return s.axis_names ? "Union[str, Sequence[float]]" : "Sequence[float]"; }
};

/// Enums cross as their names (EnumNames<M>).
template <class M>
struct Convert<M, std::enable_if_t<std::is_enum_v<M>>> {
  static constexpr const char* type = "str";
  template <class S>
  static M from(py::handle o, const Setting<S, M>& s) {
    return parse_name<M>(cast_setting<std::string>(o, s.name, "a str"), s.name);
  }
  template <class S>
  static py::object to(M v, py::handle, const Setting<S, M>& s) { return record(v, s); }
  template <class S>
  static py::object record(M v, const Setting<S, M>&) { return py::str(name_of(v)); }
  template <class S>
  static py::object shown(M v, const Setting<S, M>& s) { return record(v, s); }
  template <class S>
  static std::string arg_type(const Setting<S, M>&) { return type; }
};

/// A settings struct that may be given as itself or as a dict of its settings (a record read back).
template <class M>
M nested_setting(py::handle o, const std::string& name) {
  if (py::isinstance<M>(o)) return py::cast<M>(o);
  if (py::isinstance<py::dict>(o)) return make_settings<M>(py::tuple(), py::reinterpret_borrow<py::dict>(o));
  throw py::type_error(name + ": must be a " + Settings<M>::name + " or a dict of its settings, got " +
                       std::string(py::repr(o)));
}

/// A nested settings struct (ReachConfig.factorize): the property is the very member, not a copy.
template <class M>
struct Convert<M, std::enable_if_t<has_settings<M>::value>> {
  static constexpr const char* type = Settings<M>::name;
  template <class S>
  static M from(py::handle o, const Setting<S, M>& s) { return nested_setting<M>(o, s.name); }
  template <class S>
  static py::object to(M& v, py::handle self, const Setting<S, M>&) {
    return py::cast(&v, py::return_value_policy::reference_internal, self);
  }
  template <class S>
  static py::object record(const M& v, const Setting<S, M>&) { return settings_dict(v); }
  template <class S>
  static py::object shown(const M& v, const Setting<S, M>&) { return py::cast(v); }
  template <class S>
  static std::string arg_type(const Setting<S, M>&) { return std::string("Union[") + type + ", Dict[str, Any]]"; }
};

/// A list of settings structs (ArmSpec.segments): any sequence of them or of dicts of their settings in;
/// the property is a list of copies (as pybind11 gives any std::vector).
template <class M>
struct Convert<std::vector<M>, std::enable_if_t<has_settings<M>::value>> {
  using V = std::vector<M>;
  static inline const std::string type = std::string("List[") + Settings<M>::name + "]";
  template <class S>
  static V from(py::handle o, const Setting<S, V>& s) {
    if (!py::isinstance<py::sequence>(o) || py::isinstance<py::str>(o))
      throw py::type_error(std::string(s.name) + ": must be a sequence of " + Settings<M>::name + ", got " +
                           std::string(py::repr(o)));
    const auto seq = py::reinterpret_borrow<py::sequence>(o);
    V out;
    for (std::size_t i = 0; i < seq.size(); ++i)
      out.push_back(nested_setting<M>(seq[i], std::string(s.name) + "[" + show(i) + "]"));
    return out;
  }
  template <class S>
  static py::object to(const V& v, py::handle, const Setting<S, V>&) { return py::cast(v); }
  template <class S>
  static py::object record(const V& v, const Setting<S, V>&) {
    py::list out;
    for (const M& x : v) out.append(settings_dict(x));
    return out;
  }
  template <class S>
  static py::object shown(const V& v, const Setting<S, V>&) { return py::cast(v); }
  template <class S>
  static std::string arg_type(const Setting<S, V>&) {
    return std::string("Sequence[Union[") + Settings<M>::name + ", Dict[str, Any]]]";
  }
};

template <class T>
using ConvertOf = Convert<typename std::decay_t<T>::member_type>;

// ---- What the table generates ------------------------------------------------------------------------------

/// The keywords given (kwargs, and positional arguments under their settings' names); TypeError for positional
/// arguments beyond `positional`, for one given twice, and for a keyword that names no setting.
py::dict given_settings(const char* cls, const std::vector<std::string>& names,
                        const std::vector<std::string>& positional, const py::args& args, const py::dict& kwargs);

template <class S>
std::vector<std::string> setting_names(bool positional_only) {
  std::vector<std::string> out;
  for_each_setting<S>([&](const auto& s) {
    if (!positional_only || s.positional) out.emplace_back(s.name);
  });
  return out;
}

/// S from Python arguments: a default-constructed S (the one source of every default), the given settings
/// converted in table order, then Settings<S>::check.
template <class S>
S make_settings(const py::args& args, const py::dict& kwargs) {
  const py::dict given = given_settings(Settings<S>::name, setting_names<S>(false), setting_names<S>(true), args, kwargs);
  S c{};
  for_each_setting<S>([&](const auto& s) {
    if (given.contains(s.name)) c.*s.member = ConvertOf<decltype(s)>::from(py::object(given[s.name]), s);
  });
  Settings<S>::check(c);
  return c;
}

template <class S>
py::dict settings_dict(const S& c) {
  py::dict d;
  for_each_setting<S>([&](const auto& s) { d[s.name] = ConvertOf<decltype(s)>::record(c.*s.member, s); });
  return d;
}

template <class S>
std::string settings_repr(const S& c) {
  std::string out = std::string(Settings<S>::name) + "(";
  const char* sep = "";
  for_each_setting<S>([&](const auto& s) {
    out += sep + std::string(s.name) + "=" + std::string(py::repr(ConvertOf<decltype(s)>::shown(c.*s.member, s)));
    sep = ", ";
  });
  return out + ")";
}

/// ((name, attribute type, argument type, doc, positional), ...) in table order.
template <class S>
py::tuple settings_table() {
  py::list rows;
  for_each_setting<S>([&](const auto& s) {
    using C = ConvertOf<decltype(s)>;
    rows.append(py::make_tuple(s.name, std::string(C::type), C::arg_type(s), s.doc, s.positional));
  });
  return py::tuple(rows);
}

/// The constructor's docstring: every setting with its default and doc.
template <class S>
std::string settings_doc() {
  const S def{};
  std::string out = std::string(Settings<S>::doc) + "\n\nSettings (keyword arguments; the defaults are a default-constructed C++ " +
                    Settings<S>::name + "'s):";
  for_each_setting<S>([&](const auto& s) {
    out += "\n  " + std::string(s.name) + " = " + std::string(py::repr(ConvertOf<decltype(s)>::shown(def.*s.member, s))) +
           ": " + s.doc;
  });
  return out;
}

/// Assigns member m of c, then checks c; when the check throws, m gets its old value back.
template <class S, class M>
void set_checked(S& c, M S::*m, M value) {
  M old = std::move(c.*m);
  c.*m = std::move(value);
  try {
    Settings<S>::check(c);
  } catch (...) {
    c.*m = std::move(old);
    throw;
  }
}

/// Registers S as the class Settings<S>::name with everything the table generates; returns it for more.
template <class S>
py::class_<S> bind_settings(py::module_& m) {
  py::class_<S> cls(m, Settings<S>::name, Settings<S>::doc);
  cls.def(py::init([](const py::args& args, const py::kwargs& kwargs) { return make_settings<S>(args, kwargs); }),
          settings_doc<S>().c_str());
  for_each_setting<S>([&](const auto& s) {
    using C = ConvertOf<decltype(s)>;
    cls.def_property(
        s.name, [s](const py::object& self) { return C::to(self.cast<S&>().*s.member, self, s); },
        [s](S& c, const py::object& v) { set_checked(c, s.member, C::from(v, s)); }, s.doc);
  });
  cls.def("to_dict", &settings_dict<S>, "A JSON-able record of the settings, keys in table order.");
  cls.def("__repr__", &settings_repr<S>);
  cls.attr("_settings") = settings_table<S>();
  return cls;
}

}  // namespace cmlarm::py_bind
