#pragma once
// One list of a summary's fields, for writing its JSON and for reading it back. The services
// write OUT/<service>.json and the launcher reads them again (launch/service_reports.hpp); with
// one list per type the reader cannot drift from the writer, and no key is spelled twice
// (Drake's Serialize(Archive*) with DRAKE_NVP). A type lists its fields once, beside its
// definition, as a template over the visitor:
//
//   template <core::FieldsOf<DynamicsSummary> S, class Visit>
//   void fields(S& s, Visit& v) {
//     v("last_tick", s.last_tick);
//     v("final_mode", s.final_mode, ModeCodec{});   // through a codec: static to(T) / from(Json, T&)
//     v.derived("rejected_total", s.rejected_total());  // a total of other fields: written only
//     v.object("topics", [&](auto& t) { t("qvsim/state", s.state_stats); });  // a nested group
//   }
//
// and core::write_fields(s) / core::read_fields(json, s) walk it. Member types: numbers, bool,
// strings, Eigen vectors (arrays), std::optional<T> (absent key when empty), maps from text to a
// member type (an object), and any type that has fields() of its own (a nested object).
// Reading is tolerant and says what it could not read: a missing key (other than an optional's)
// or a member of the wrong type leaves that field as it was and adds "PATH/key: reason" to the
// problems. A double written as null (non-finite, core/json_file.hpp) reads back as NaN.
#include <concepts>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

#include "core/json_file.hpp"

namespace qvsim::core {

/// S is T, const or not: fields() takes both (written from const, read into mutable).
template <class S, class T>
concept FieldsOf = std::same_as<std::remove_const_t<S>, T>;

class FieldWriter;
class FieldReader;

template <class T>
concept HasFields = requires(const T& c, T& m, FieldWriter& w, FieldReader& r) {
  fields(c, w);
  fields(m, r);
};

template <class T>
struct IsOptional : std::false_type {};
template <class T>
struct IsOptional<std::optional<T>> : std::true_type {};

template <class T>
struct IsTextMap : std::false_type {};
template <class T, class Less>
struct IsTextMap<std::map<std::string, T, Less>> : std::true_type {};

template <class T>
concept EigenVector = std::derived_from<T, Eigen::MatrixBase<T>> && T::ColsAtCompileTime == 1;

class FieldWriter final {
 public:
  explicit FieldWriter(Json& out) : out_(out) {}

  template <class T>
  void operator()(std::string_view key, const T& value) {
    if constexpr (IsOptional<T>::value) {
      if (value) {
        out_[std::string(key)] = encode(*value);
      }
    } else {
      out_[std::string(key)] = encode(value);
    }
  }
  template <class T, class Codec>
  void operator()(std::string_view key, const T& value, Codec /*codec*/) {
    out_[std::string(key)] = Codec::to(value);
  }
  template <class T>
  void derived(std::string_view key, const T& value) {
    (*this)(key, value);
  }
  /// A nested object whose members `list(visitor)` names (a group of fields of the same type).
  template <class List>
  void object(std::string_view key, List list) {
    Json nested = Json::object();
    FieldWriter w(nested);
    list(w);
    out_[std::string(key)] = std::move(nested);
  }

  template <class T>
  static Json encode(const T& value) {
    if constexpr (HasFields<T>) {
      Json nested = Json::object();
      FieldWriter w(nested);
      fields(value, w);
      return nested;
    } else if constexpr (IsTextMap<T>::value) {
      Json nested = Json::object();
      for (const auto& [name, member] : value) {
        nested[name] = encode(member);
      }
      return nested;
    } else if constexpr (EigenVector<T>) {
      Json array = Json::array();
      for (Eigen::Index i = 0; i < value.size(); ++i) {
        array.push_back(value[i]);
      }
      return array;
    } else {
      return Json(value);
    }
  }

 private:
  Json& out_;
};

class FieldReader final {
 public:
  FieldReader(const Json& in, std::string path, std::vector<std::string>& problems)
      : in_(in), path_(std::move(path)), problems_(problems) {}

  template <class T>
  void operator()(std::string_view key, T& value) {
    const Json* member = find(key);
    if constexpr (IsOptional<T>::value) {
      if (member == nullptr || member->is_null()) {
        value.reset();
        return;
      }
      typename T::value_type v{};
      if (decode(*member, v, key)) {
        value = std::move(v);
      }
    } else if (member == nullptr) {
      problems_.push_back(path_ + "/" + std::string(key) + ": missing");
    } else {
      decode(*member, value, key);
    }
  }
  template <class T, class Codec>
  void operator()(std::string_view key, T& value, Codec /*codec*/) {
    const Json* member = find(key);
    if (member == nullptr) {
      problems_.push_back(path_ + "/" + std::string(key) + ": missing");
      return;
    }
    if (!Codec::from(*member, value)) {
      problems_.push_back(path_ + "/" + std::string(key) + ": not a known value: " + member->dump());
    }
  }
  template <class T>
  void derived(std::string_view /*key*/, const T& /*value*/) {}
  template <class List>
  void object(std::string_view key, List list) {
    const Json* member = find(key);
    const std::string at = path_ + "/" + std::string(key);
    if (member == nullptr || !member->is_object()) {
      problems_.push_back(at + (member == nullptr ? ": missing" : ": not an object"));
      return;
    }
    FieldReader nested(*member, at, problems_);
    list(nested);
  }

 private:
  const Json* find(std::string_view key) const {
    if (!in_.is_object()) {
      return nullptr;
    }
    const auto it = in_.find(std::string(key));
    return it == in_.end() ? nullptr : &*it;
  }

  template <class T>
  bool decode(const Json& member, T& value, std::string_view key) {
    const std::string at = path_ + "/" + std::string(key);
    if constexpr (HasFields<T>) {
      if (!member.is_object()) {
        problems_.push_back(at + ": not an object");
        return false;
      }
      FieldReader nested(member, at, problems_);
      fields(value, nested);
      return true;
    } else if constexpr (IsTextMap<T>::value) {
      if (!member.is_object()) {
        problems_.push_back(at + ": not an object");
        return false;
      }
      T read;
      FieldReader nested(member, at, problems_);
      for (const auto& [name, entry] : member.items()) {
        nested.decode(entry, read[name], name);
      }
      value = std::move(read);
      return true;
    } else if constexpr (EigenVector<T>) {
      if (!member.is_array() || (T::SizeAtCompileTime != Eigen::Dynamic &&
                                 member.size() != static_cast<std::size_t>(T::SizeAtCompileTime))) {
        problems_.push_back(at + ": not an array of " + std::to_string(T::SizeAtCompileTime) + " numbers");
        return false;
      }
      T v(static_cast<Eigen::Index>(member.size()));
      for (std::size_t i = 0; i < member.size(); ++i) {
        if (!member[i].is_number()) {
          problems_.push_back(at + ": not an array of numbers");
          return false;
        }
        v[static_cast<Eigen::Index>(i)] = member[i].get<double>();
      }
      value = v;
      return true;
    } else {
      // A type mismatch (text where a number belongs, a fraction or a negative number where a
      // count belongs) is not read as a silent zero or a truncation.
      const auto refuse = [&](const char* belongs) {
        problems_.push_back(at + ": " + std::string(member.type_name()) + " where " + belongs + " belongs");
        return false;
      };
      if constexpr (std::is_same_v<T, bool>) {
        if (!member.is_boolean()) {
          return refuse("a boolean");
        }
      } else if constexpr (std::is_integral_v<T>) {
        if (!member.is_number_integer()) {
          return refuse("an integer");
        }
        if (std::is_unsigned_v<T> && !member.is_number_unsigned()) {
          return refuse("a count (non-negative)");
        }
      } else if constexpr (std::is_floating_point_v<T>) {
        if (member.is_null()) {  // a non-finite number is written as null (core/json_file.hpp)
          value = std::numeric_limits<T>::quiet_NaN();
          return true;
        }
        if (!member.is_number()) {
          return refuse("a number");
        }
      }
      try {
        value = member.get<T>();
        return true;
      } catch (const Json::exception& e) {
        problems_.push_back(at + ": " + e.what());
        return false;
      }
    }
  }

  const Json& in_;
  std::string path_;
  std::vector<std::string>& problems_;
};

/// The JSON object of `value`'s fields.
template <HasFields T>
Json write_fields(const T& value) {
  return FieldWriter::encode(value);
}

/// Reads `in`'s members into `value`'s fields; the problems found ("PATH/key: reason"), none
/// when every field was read. `path` names the document in them ("dynamics.json").
template <HasFields T>
std::vector<std::string> read_fields(const Json& in, T& value, const std::string& path) {
  std::vector<std::string> problems;
  if (!in.is_object()) {
    problems.push_back(path + ": not a JSON object");
    return problems;
  }
  FieldReader r(in, path, problems);
  fields(value, r);
  return problems;
}

}  // namespace qvsim::core
