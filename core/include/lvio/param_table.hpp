#pragma once
// An options struct and its declared parameters, bound by name: each parameter names the field it fills, and its
// default is that field's value in a default-constructed struct, so a default and its unit are written once (the
// struct holds the default, the table the name, unit, range and description). specs() declares the parameters
// for config checking and --describe; fill() reads validated Params into a struct by name, never by position.
//
//   const ParamTable<KltOptions> table = ParamTable<KltOptions>()
//       .integer("klt_window", [](KltOptions& o) -> int& { return o.window; }, "px", "KLT window side", 5, 101);
#include <Eigen/Core>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "lvio/params.hpp"

namespace lvio {

template <class S>
class ParamTable {
 public:
  template <class T>
  using Field = std::function<T&(S&)>;

  ParamTable& boolean(std::string name, Field<bool> field, std::string description) {
    const bool def = field(defaults_);
    specs_.push_back(ParamSpec::boolean(name, def, std::move(description)));
    fills_.push_back([name, field](S& s, const Params& p) { field(s) = p.get_bool(name); });
    return *this;
  }
  // An integer field of any width; the bounds are checked by the config reader before fill() runs.
  template <class Int, class = std::enable_if_t<std::is_integral_v<Int> && !std::is_same_v<Int, bool>>>
  ParamTable& integer(std::string name, Field<Int> field, std::string unit, std::string description,
                      std::optional<double> min = {}, std::optional<double> max = {}) {
    const auto def = static_cast<std::int64_t>(field(defaults_));
    specs_.push_back(ParamSpec::integer(name, def, std::move(unit), std::move(description), min, max));
    fills_.push_back([name, field](S& s, const Params& p) { field(s) = static_cast<Int>(p.get_int(name)); });
    return *this;
  }
  ParamTable& real(std::string name, Field<double> field, std::string unit, std::string description,
                   std::optional<double> min = {}, std::optional<double> max = {}) {
    const double def = field(defaults_);
    specs_.push_back(ParamSpec::real(name, def, std::move(unit), std::move(description), min, max));
    fills_.push_back([name, field](S& s, const Params& p) { field(s) = p.get_double(name); });
    return *this;
  }
  // A string field with a fixed set of values.
  ParamTable& text(std::string name, Field<std::string> field, std::string description,
                   std::vector<std::string> choices = {}) {
    const std::string def = field(defaults_);
    specs_.push_back(ParamSpec::text(name, def, std::move(description), std::move(choices)));
    fills_.push_back([name, field](S& s, const Params& p) { field(s) = p.get_string(name); });
    return *this;
  }
  // A field of another type (an enum, say), read from a string parameter: `values` maps each text to the field's
  // value, and the struct's default must be one of them.
  template <class T>
  ParamTable& choice(std::string name, Field<T> field, std::string description,
                     std::vector<std::pair<std::string, T>> values) {
    std::string def;
    std::vector<std::string> names;
    for (const auto& [text, value] : values) {
      names.push_back(text);
      if (value == field(defaults_)) def = text;
    }
    if (def.empty()) throw std::logic_error("parameter '" + name + "': the struct's default is none of its values");
    specs_.push_back(ParamSpec::text(name, def, std::move(description), names));
    fills_.push_back([name, field, values](S& s, const Params& p) {
      for (const auto& [text, value] : values)
        if (text == p.get_string(name)) field(s) = value;
    });
    return *this;
  }

  // A 3-vector field, written [x, y, z]; fill() throws ConfigError naming the parameter unless it has 3 numbers.
  ParamTable& vector3(std::string name, Field<Eigen::Vector3d> field, std::string unit, std::string description) {
    const Eigen::Vector3d def = field(defaults_);
    specs_.push_back(ParamSpec::reals(name, "[" + format_number(def.x()) + ", " + format_number(def.y()) + ", " +
                                                format_number(def.z()) + "]",
                                      std::move(unit), std::move(description)));
    fills_.push_back([name, field](S& s, const Params& p) {
      const std::vector<double>& v = p.get_doubles(name);
      if (v.size() != 3) throw ConfigError(p.where(name) + ": expected 3 numbers [x, y, z], got " + std::to_string(v.size()));
      field(s) = Eigen::Vector3d(v[0], v[1], v[2]);
    });
    return *this;
  }

  // The same for a field that is a direct member: `&Options::rate`.
  ParamTable& boolean(std::string name, bool S::*member, std::string description) {
    return boolean(std::move(name), at(member), std::move(description));
  }
  template <class Int, class = std::enable_if_t<std::is_integral_v<Int> && !std::is_same_v<Int, bool>>>
  ParamTable& integer(std::string name, Int S::*member, std::string unit, std::string description,
                      std::optional<double> min = {}, std::optional<double> max = {}) {
    return integer<Int>(std::move(name), at(member), std::move(unit), std::move(description), min, max);
  }
  ParamTable& real(std::string name, double S::*member, std::string unit, std::string description,
                   std::optional<double> min = {}, std::optional<double> max = {}) {
    return real(std::move(name), at(member), std::move(unit), std::move(description), min, max);
  }
  ParamTable& text(std::string name, std::string S::*member, std::string description,
                   std::vector<std::string> choices = {}) {
    return text(std::move(name), at(member), std::move(description), std::move(choices));
  }
  ParamTable& vector3(std::string name, Eigen::Vector3d S::*member, std::string unit, std::string description) {
    return vector3(std::move(name), at(member), std::move(unit), std::move(description));
  }
  template <class T>
  ParamTable& choice(std::string name, T S::*member, std::string description,
                     std::vector<std::pair<std::string, T>> values) {
    return choice<T>(std::move(name), at(member), std::move(description), std::move(values));
  }

  const std::vector<ParamSpec>& specs() const { return specs_; }
  // Starts from `base` (defaults) and sets every bound field from `p`.
  S fill(const Params& p, S base = S{}) const {
    for (const auto& f : fills_) f(base, p);
    return base;
  }

 private:
  template <class T>
  static Field<T> at(T S::*member) {
    return [member](S& s) -> T& { return s.*member; };
  }

  S defaults_{};
  std::vector<ParamSpec> specs_;
  std::vector<std::function<void(S&, const Params&)>> fills_;
};

}  // namespace lvio
