#pragma once
// Node parameters: declared with a type, a default, an optional range and a description;
// overridden from ROS 2 parameter files; settable at run time (locally or over the
// rcl_interfaces services). Values have the ten ROS 2 parameter types.

#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace vantage {

/// Same numbering as rcl_interfaces/msg/ParameterType.
enum class ParameterType : std::uint8_t {
  kNotSet = 0, kBool, kInteger, kDouble, kString, kByteArray, kBoolArray, kIntegerArray,
  kDoubleArray, kStringArray,
};
std::string_view to_string(ParameterType type);

class ParameterValue {
 public:
  using Storage =
      std::variant<std::monostate, bool, std::int64_t, double, std::string,
                   std::vector<std::uint8_t>, std::vector<bool>, std::vector<std::int64_t>,
                   std::vector<double>, std::vector<std::string>>;

  ParameterValue() = default;
  ParameterValue(bool v) : v_(v) {}                 // NOLINT(google-explicit-constructor)
  ParameterValue(int v) : v_(std::int64_t{v}) {}    // NOLINT(google-explicit-constructor)
  ParameterValue(std::int64_t v) : v_(v) {}         // NOLINT(google-explicit-constructor)
  ParameterValue(double v) : v_(v) {}               // NOLINT(google-explicit-constructor)
  ParameterValue(const char* v) : v_(std::string(v)) {}  // NOLINT(google-explicit-constructor)
  ParameterValue(std::string v) : v_(std::move(v)) {}    // NOLINT(google-explicit-constructor)
  ParameterValue(std::vector<std::uint8_t> v) : v_(std::move(v)) {}  // NOLINT
  ParameterValue(std::vector<bool> v) : v_(std::move(v)) {}          // NOLINT
  ParameterValue(std::vector<std::int64_t> v) : v_(std::move(v)) {}  // NOLINT
  ParameterValue(std::vector<double> v) : v_(std::move(v)) {}        // NOLINT
  ParameterValue(std::vector<std::string> v) : v_(std::move(v)) {}   // NOLINT

  ParameterType type() const { return static_cast<ParameterType>(v_.index()); }
  const Storage& storage() const { return v_; }
  template <typename T>
  const T* get_if() const {
    return std::get_if<T>(&v_);
  }
  /// YAML-like text: 3, 2.5, true, 'text', [1, 2].
  std::string to_string() const;
  bool operator==(const ParameterValue&) const = default;

 private:
  Storage v_;
};

struct FloatingPointRange {
  double from = 0.0;
  double to = 0.0;
  double step = 0.0;  ///< 0: any value in [from, to]
};
struct IntegerRange {
  std::int64_t from = 0;
  std::int64_t to = 0;
  std::uint64_t step = 0;
};

struct ParameterDescriptor {
  std::string description;
  std::string additional_constraints;
  bool read_only = false;
  std::optional<FloatingPointRange> floating_point_range;
  std::optional<IntegerRange> integer_range;
};

/// A value for a parameter from a file or a command line, with where it came from.
struct ParameterOverride {
  std::string name;
  ParameterValue value;
  std::string source;  ///< "config/slam.yaml:12" or "command line"
};

/// One node section of a ROS 2 parameter file (see parameter_file.hpp).
struct ParameterFileSection {
  std::string node_pattern;  ///< "/robot/slam", "/**", "slam" (any namespace)
  std::vector<ParameterOverride> parameters;
};

struct ParameterFile {
  std::string path;
  std::vector<ParameterFileSection> sections;
};

struct SetParameterResult {
  bool successful = true;
  std::string reason;
};

/// The parameters of one node. Thread safe.
class ParameterStore {
 public:
  using Validator = std::function<SetParameterResult(const std::string& name,
                                                     const ParameterValue& value)>;

  explicit ParameterStore(std::vector<ParameterOverride> overrides = {});

  /// Declares a parameter and returns its value: the override if one was given (checked against
  /// the type and range; an integer override is accepted for a double), else the default.
  /// A bad override is recorded as an error (see errors()) and the default is used.
  ParameterValue declare(const std::string& name, const ParameterValue& default_value,
                         const ParameterDescriptor& descriptor);
  bool has(const std::string& name) const;
  std::optional<ParameterValue> get(const std::string& name) const;
  std::optional<ParameterDescriptor> describe(const std::string& name) const;
  std::vector<std::string> names() const;

  /// Sets a declared parameter: type, range, read-only and the validators must all accept it.
  SetParameterResult set(const std::string& name, const ParameterValue& value);
  /// Validators run before a change is accepted; observers after (outside the lock).
  void add_validator(Validator validator);
  void add_observer(std::function<void(const std::string&, const ParameterValue&)> observer);

  /// Marks the overrides of names starting with `prefix` as used and returns them (for a
  /// component that knows them to be meant for a part it does not load, e.g. another planner).
  std::vector<ParameterOverride> take_overrides(const std::string& prefix);
  /// Overrides that no declare() consumed (unknown parameters for this node).
  std::vector<ParameterOverride> unused_overrides() const;
  /// Where the value of `name` came from when an override set it ("config/slam.yaml:12").
  std::optional<std::string> override_source(const std::string& name) const;
  /// Errors found while declaring (wrong type, out of range), with their source.
  std::vector<std::string> errors() const;

 private:
  struct Entry {
    ParameterValue value;
    ParameterDescriptor descriptor;
  };
  SetParameterResult check(const std::string& name, const Entry& entry,
                           const ParameterValue& value) const;

  mutable std::mutex mutex_;
  std::map<std::string, Entry> entries_;
  std::vector<ParameterOverride> overrides_;
  std::vector<bool> override_used_;
  std::vector<std::string> errors_;
  std::vector<Validator> validators_;
  std::vector<std::function<void(const std::string&, const ParameterValue&)>> observers_;
};

/// Converts a typed C++ value to the parameter variant and back.
template <typename T>
struct ParameterTraits;
template <>
struct ParameterTraits<bool> {
  static constexpr ParameterType kType = ParameterType::kBool;
  static bool from(const ParameterValue& v) { return *v.get_if<bool>(); }
};
template <>
struct ParameterTraits<std::int64_t> {
  static constexpr ParameterType kType = ParameterType::kInteger;
  static std::int64_t from(const ParameterValue& v) { return *v.get_if<std::int64_t>(); }
};
template <>
struct ParameterTraits<int> {
  static constexpr ParameterType kType = ParameterType::kInteger;
  static int from(const ParameterValue& v) { return static_cast<int>(*v.get_if<std::int64_t>()); }
};
template <>
struct ParameterTraits<double> {
  static constexpr ParameterType kType = ParameterType::kDouble;
  static double from(const ParameterValue& v) { return *v.get_if<double>(); }
};
template <>
struct ParameterTraits<std::string> {
  static constexpr ParameterType kType = ParameterType::kString;
  static std::string from(const ParameterValue& v) { return *v.get_if<std::string>(); }
};
template <>
struct ParameterTraits<std::vector<double>> {
  static constexpr ParameterType kType = ParameterType::kDoubleArray;
  static std::vector<double> from(const ParameterValue& v) {
    return *v.get_if<std::vector<double>>();
  }
};
template <>
struct ParameterTraits<std::vector<std::int64_t>> {
  static constexpr ParameterType kType = ParameterType::kIntegerArray;
  static std::vector<std::int64_t> from(const ParameterValue& v) {
    return *v.get_if<std::vector<std::int64_t>>();
  }
};
template <>
struct ParameterTraits<std::vector<std::string>> {
  static constexpr ParameterType kType = ParameterType::kStringArray;
  static std::vector<std::string> from(const ParameterValue& v) {
    return *v.get_if<std::vector<std::string>>();
  }
};
template <>
struct ParameterTraits<std::vector<bool>> {
  static constexpr ParameterType kType = ParameterType::kBoolArray;
  static std::vector<bool> from(const ParameterValue& v) { return *v.get_if<std::vector<bool>>(); }
};

}  // namespace vantage
