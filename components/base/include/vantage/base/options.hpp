#pragma once
// Options that describe themselves: a Schema<T> lists, for an options struct T, each option's
// name, the member it sets, its range, unit and description; the default is the member's
// initialiser (read from a default-constructed T). A library keeps the schema of its options
// beside their validate(), and one binder (vantage::bind in the framework) declares, reads,
// range-checks and updates them as node parameters from the schema alone, so an option is
// written down once.
//
//   Schema<CsqmiOptions> s;
//   s.add("beams", &CsqmiOptions::beams, {1, 100000}, "", "Beams of a panorama over 360 degrees")
//    .add("max_range", &CsqmiOptions::max_range, {0.05, 100.0}, "m", "Range of a beam");
//
// Ranges are inclusive. Cross-field checks stay in T::validate() (any result with operator bool
// and error().message); the schema runs it after every change. No DDS, no framework.

#include <algorithm>
#include <chrono>
#include <concepts>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include <fmt/format.h>

namespace vantage::options {

/// The value of one option, as parameters carry it.
using Value = std::variant<bool, std::int64_t, double, std::string, std::vector<double>,
                           std::vector<std::int64_t>, std::vector<std::string>>;

enum class Kind : std::uint8_t {
  kBool, kInteger, kDouble, kString, kDoubleArray, kIntegerArray, kStringArray,
};

/// The range of a number option: [min, max], either end open with min_exclusive /
/// max_exclusive ({.min = 0.0, .max = 1.0, .min_exclusive = true} is (0, 1]).
template <typename N>
struct Range {
  N min;
  N max;
  bool min_exclusive = false;
  bool max_exclusive = false;

  bool contains(N x) const {
    return (min_exclusive ? x > min : x >= min) && (max_exclusive ? x < max : x <= max);
  }
};

/// One option, type-erased: get and set act on the options struct the schema describes.
struct Field {
  std::string name;         ///< "beams", "drive.radius" (parameter name below the prefix)
  Kind kind = Kind::kDouble;
  std::string unit;         ///< "m", "rad/s", "s", "" for counts and flags
  std::string description;  ///< what it does, for a person
  std::optional<Range<double>> real_range;
  std::optional<Range<std::int64_t>> integer_range;
  std::vector<std::string> choices;  ///< the values a string option may take (empty: any)
  bool read_only = false;            ///< fixed once the owner is built
  std::function<Value(const void* options)> get;
  /// Sets a value of the field's kind; a value outside the range or choices is refused with a
  /// message (the binder checks before it calls, a direct caller may rely on it).
  std::function<std::optional<std::string>(void* options, const Value& value)> set;

  /// "Range of a beam [m]".
  std::string full_description() const {
    return unit.empty() ? description : description + " [" + unit + "]";
  }
};

namespace detail {

template <typename T>
concept HasValidate = requires(const T& t) {
  { static_cast<bool>(t.validate()) };
  { t.validate().error().message } -> std::convertible_to<std::string>;
};

/// A number from an integer or a real value; nullopt for any other kind.
inline std::optional<double> real_of(const Value& v) {
  if (const auto* d = std::get_if<double>(&v)) return *d;
  if (const auto* i = std::get_if<std::int64_t>(&v)) return static_cast<double>(*i);
  return std::nullopt;
}

/// A check returning either optional<string> (the problem) or a result (operator bool,
/// error().message), as one returning optional<string>.
template <typename T, typename F>
std::function<std::optional<std::string>(const T&)> as_check(F check) {
  using R = std::invoke_result_t<F, const T&>;
  if constexpr (std::is_convertible_v<R, std::optional<std::string>>) {
    return check;
  } else {
    return [check = std::move(check)](const T& o) -> std::optional<std::string> {
      auto r = check(o);
      if (r) return std::nullopt;
      return std::string(r.error().message);
    };
  }
}

template <typename V>
std::string describe_range(const Range<V>& r) {
  return fmt::format("{}{}, {}{}", r.min_exclusive ? "(" : "[", r.min, r.max,
                     r.max_exclusive ? ")" : "]");
}

}  // namespace detail

/// The options of a struct T. Building a schema with two options of one name throws
/// std::logic_error (a programming error, found by the owner's first test).
template <typename T>
class Schema {
 public:
  using Options = T;
  /// The cross-field check: "" or nullopt when `options` are consistent.
  using Check = std::function<std::optional<std::string>(const T&)>;

  Schema() {
    if constexpr (detail::HasValidate<T>) {
      check_ = detail::as_check<T>([](const T& o) { return o.validate(); });
    }
  }

  /// An integer option (int, int64, uint32 ... members), range inclusive.
  template <typename M>
    requires(std::integral<M> && !std::same_as<M, bool>)
  Schema& add(std::string name, M T::*member, Range<std::int64_t> range, std::string unit,
              std::string description) {
    return add_integer<M>(std::move(name), accessor(member), range, std::move(unit),
                          std::move(description));
  }
  /// An integer option reached through `at`, a generic accessor of a nested member:
  /// [](auto& o) -> auto& { return o.model.beams; }. The add_* forms below take the same.
  template <typename M, typename At>
    requires(std::integral<M> && !std::same_as<M, bool>)
  Schema& add_integer(std::string name, At at, Range<std::int64_t> range, std::string unit,
                      std::string description) {
    Field f = make(std::move(name), Kind::kInteger, std::move(unit), std::move(description));
    f.integer_range = range;
    f.get = [at](const void* o) -> Value {
      return static_cast<std::int64_t>(at(*static_cast<const T*>(o)));
    };
    const std::string n = f.name;
    f.set = [at, range, n](void* o, const Value& v) -> std::optional<std::string> {
      const auto* x = std::get_if<std::int64_t>(&v);
      if (x == nullptr) return n + ": an integer is required";
      if (!range.contains(*x)) {
        return n + ": " + std::to_string(*x) + " is outside " + detail::describe_range(range);
      }
      at(*static_cast<T*>(o)) = static_cast<M>(*x);
      return std::nullopt;
    };
    return push(std::move(f));
  }

  /// A real option (double or float member), range inclusive.
  template <typename M>
    requires std::floating_point<M>
  Schema& add(std::string name, M T::*member, Range<double> range, std::string unit,
              std::string description) {
    return add_real<M>(std::move(name), accessor(member), range, std::move(unit),
                       std::move(description));
  }
  template <typename M, typename At>
    requires std::floating_point<M>
  Schema& add_real(std::string name, At at, Range<double> range, std::string unit,
                   std::string description) {
    Field f = make(std::move(name), Kind::kDouble, std::move(unit), std::move(description));
    f.real_range = range;
    f.get = [at](const void* o) -> Value {
      return static_cast<double>(at(*static_cast<const T*>(o)));
    };
    const std::string n = f.name;
    f.set = [at, range, n](void* o, const Value& v) -> std::optional<std::string> {
      const std::optional<double> real = detail::real_of(v);
      if (!real) return n + ": a number is required";
      const double x = *real;
      if (!range.contains(x)) {
        return fmt::format("{}: {} is outside ", n, x) + detail::describe_range(range);
      }
      at(*static_cast<T*>(o)) = static_cast<M>(x);
      return std::nullopt;
    };
    return push(std::move(f));
  }

  /// A duration option given in seconds (std::chrono::duration member).
  template <typename Rep, typename Period>
  Schema& add(std::string name, std::chrono::duration<Rep, Period> T::*member, Range<double> range,
              std::string description) {
    using D = std::chrono::duration<Rep, Period>;
    Field f = make(std::move(name), Kind::kDouble, "s", std::move(description));
    f.real_range = range;
    f.get = [member](const void* o) -> Value {
      return std::chrono::duration<double>(static_cast<const T*>(o)->*member).count();
    };
    const std::string n = f.name;
    f.set = [member, range, n](void* o, const Value& v) -> std::optional<std::string> {
      const std::optional<double> real = detail::real_of(v);
      if (!real) return n + ": a number of seconds is required";
      const double x = *real;
      if (!range.contains(x)) {
        return fmt::format("{}: {} s is outside ", n, x) + detail::describe_range(range);
      }
      static_cast<T*>(o)->*member =
          std::chrono::round<D>(std::chrono::duration<double>(x));
      return std::nullopt;
    };
    return push(std::move(f));
  }

  /// A flag.
  Schema& add(std::string name, bool T::*member, std::string description) {
    return add_flag(std::move(name), accessor(member), std::move(description));
  }
  template <typename At>
  Schema& add_flag(std::string name, At at, std::string description) {
    Field f = make(std::move(name), Kind::kBool, "", std::move(description));
    f.get = [at](const void* o) -> Value { return at(*static_cast<const T*>(o)); };
    const std::string n = f.name;
    f.set = [at, n](void* o, const Value& v) -> std::optional<std::string> {
      const auto* b = std::get_if<bool>(&v);
      if (b == nullptr) return n + ": true or false is required";
      at(*static_cast<T*>(o)) = *b;
      return std::nullopt;
    };
    return push(std::move(f));
  }

  /// A text option; with `choices`, one of them.
  Schema& add(std::string name, std::string T::*member, std::string description,
              std::vector<std::string> choices = {}) {
    return add_text(std::move(name), accessor(member), std::move(description), std::move(choices));
  }
  template <typename At>
  Schema& add_text(std::string name, At at, std::string description,
                   std::vector<std::string> choices = {}) {
    Field f = make(std::move(name), Kind::kString, "", std::move(description));
    f.choices = choices;
    f.get = [at](const void* o) -> Value {
      return std::string(at(*static_cast<const T*>(o)));
    };
    const std::string n = f.name;
    f.set = [at, n, choices](void* o, const Value& v) -> std::optional<std::string> {
      const auto* s = std::get_if<std::string>(&v);
      if (s == nullptr) return n + ": a string is required";
      if (!choices.empty() && std::find(choices.begin(), choices.end(), *s) == choices.end()) {
        std::string known;
        for (const auto& c : choices) known += (known.empty() ? "" : ", ") + c;
        return n + ": '" + *s + "' is not one of " + known;
      }
      at(*static_cast<T*>(o)) = *s;
      return std::nullopt;
    };
    return push(std::move(f));
  }

  /// An enumeration given by name: one of `names` (name -> value).
  template <typename E>
    requires std::is_enum_v<E>
  Schema& add(std::string name, E T::*member, std::vector<std::pair<std::string, E>> names,
              std::string description) {
    std::vector<std::string> choices;
    for (const auto& [n, e] : names) choices.push_back(n);
    Field f = make(std::move(name), Kind::kString, "", std::move(description));
    f.choices = choices;
    f.get = [member, names](const void* o) -> Value {
      const E e = static_cast<const T*>(o)->*member;
      for (const auto& [n, v] : names) {
        if (v == e) return n;
      }
      return std::string();
    };
    const std::string n = f.name;
    f.set = [member, names, n, choices](void* o, const Value& v) -> std::optional<std::string> {
      const auto* s = std::get_if<std::string>(&v);
      if (s == nullptr) return n + ": a string is required";
      for (const auto& [name, e] : names) {
        if (name == *s) {
          static_cast<T*>(o)->*member = e;
          return std::nullopt;
        }
      }
      std::string known;
      for (const auto& c : choices) known += (known.empty() ? "" : ", ") + c;
      return n + ": '" + *s + "' is not one of " + known;
    };
    return push(std::move(f));
  }

  /// A list option (vector<double>, vector<int64_t>, vector<string>); `size` fixes its length
  /// when set.
  template <typename V>
    requires(std::same_as<V, std::vector<double>> || std::same_as<V, std::vector<std::int64_t>> ||
             std::same_as<V, std::vector<std::string>>)
  Schema& add(std::string name, V T::*member, std::string unit, std::string description,
              std::optional<std::size_t> size = std::nullopt) {
    return add_list<V>(std::move(name), accessor(member), std::move(unit), std::move(description),
                       size);
  }
  template <typename V, typename At>
  Schema& add_list(std::string name, At at, std::string unit, std::string description,
                   std::optional<std::size_t> size = std::nullopt) {
    const Kind kind = std::same_as<V, std::vector<double>>         ? Kind::kDoubleArray
                      : std::same_as<V, std::vector<std::int64_t>> ? Kind::kIntegerArray
                                                                   : Kind::kStringArray;
    Field f = make(std::move(name), kind, std::move(unit), std::move(description));
    f.get = [at](const void* o) -> Value { return at(*static_cast<const T*>(o)); };
    const std::string n = f.name;
    f.set = [at, n, size](void* o, const Value& v) -> std::optional<std::string> {
      V list;
      if (const auto* x = std::get_if<V>(&v)) {
        list = *x;
      } else if constexpr (std::same_as<V, std::vector<double>>) {
        const auto* ints = std::get_if<std::vector<std::int64_t>>(&v);
        if (ints == nullptr) return n + ": a list of numbers is required";
        for (std::int64_t i : *ints) list.push_back(static_cast<double>(i));
      } else {
        return n + ": a list of the option's type is required";
      }
      if (size && list.size() != *size) {
        return n + ": " + std::to_string(*size) + " values are required, not " +
               std::to_string(list.size());
      }
      at(*static_cast<T*>(o)) = std::move(list);
      return std::nullopt;
    };
    return push(std::move(f));
  }

  /// The options of `sub`, reached through `member`, under "prefix." (prefix "" adds them as
  /// they are named in `sub`).
  template <typename S>
  Schema& nest(const std::string& prefix, S T::*member, const Schema<S>& sub) {
    return nest_at(prefix, [member](auto& t) -> auto& { return t.*member; }, sub);
  }
  /// The same through a generic accessor [](auto& o) -> auto& { return o.part; }.
  template <typename S, typename At>
  Schema& nest_at(const std::string& prefix, At at, const Schema<S>& sub) {
    for (const Field& inner : sub.fields()) {
      Field f = inner;
      f.name = prefix.empty() ? inner.name : prefix + "." + inner.name;
      auto get = inner.get;
      auto set = inner.set;
      f.get = [at, get](const void* o) {
        return get(&at(*static_cast<const T*>(o)));
      };
      f.set = [at, set, inner = inner.name, outer = f.name](void* o, const Value& v) {
        auto e = set(&at(*static_cast<T*>(o)), v);
        if (e && e->starts_with(inner + ":")) e = outer + e->substr(inner.size());
        return e;
      };
      push(std::move(f));
    }
    if (sub.has_check()) {
      auto inner_check = sub;
      auto outer = check_;
      check_ = [at, inner_check, outer](const T& t) -> std::optional<std::string> {
        if (outer) {
          if (auto e = outer(t)) return e;
        }
        return inner_check.check(at(t));
      };
    }
    return *this;
  }

  /// Marks the option added last as fixed once its owner is built.
  Schema& read_only() {
    if (fields_.empty()) throw std::logic_error("read_only() before any option");
    fields_.back().read_only = true;
    return *this;
  }
  /// Leaves out an option (one a caller sets itself, e.g. a clearance shared by planners).
  Schema& without(const std::string& name) {
    std::erase_if(fields_, [&](const Field& f) { return f.name == name; });
    return *this;
  }
  /// Replaces the cross-field check (default: T::validate()); {} removes it.
  Schema& check_with(Check check) {
    check_ = std::move(check);
    return *this;
  }
  /// The same with a callable returning optional<string> or a result (operator bool,
  /// error().message): check_with([](const T& o) { return o.part.validate(); }).
  template <typename F>
    requires std::invocable<const F&, const T&>
  Schema& check_with(F check) {
    check_ = detail::as_check<T>(std::move(check));
    return *this;
  }

  const std::vector<Field>& fields() const { return fields_; }
  const Field* find(std::string_view name) const {
    for (const Field& f : fields_) {
      if (f.name == name) return &f;
    }
    return nullptr;
  }
  bool has_check() const { return static_cast<bool>(check_); }
  /// The first option of `options` outside its range or choices, as a message (a library's
  /// validate() calls it, so that a range is written once, here).
  std::optional<std::string> check_fields(const T& options) const {
    for (const Field& f : fields_) {
      T copy = options;
      if (auto e = f.set(&copy, f.get(&options))) return e;
    }
    return std::nullopt;
  }
  /// The cross-field check on `options`: nullopt when they are consistent.
  std::optional<std::string> check(const T& options) const {
    if (!check_) return std::nullopt;
    auto e = check_(options);
    if (e && e->empty()) return std::nullopt;
    return e;
  }

 private:
  template <typename M>
  static auto accessor(M T::*member) {
    return [member](auto& t) -> auto& { return t.*member; };
  }
  static Field make(std::string name, Kind kind, std::string unit, std::string description) {
    Field f;
    f.name = std::move(name);
    f.kind = kind;
    f.unit = std::move(unit);
    f.description = std::move(description);
    return f;
  }
  Schema& push(Field f) {
    if (find(f.name) != nullptr) throw std::logic_error("option '" + f.name + "' added twice");
    fields_.push_back(std::move(f));
    return *this;
  }

  std::vector<Field> fields_;
  Check check_;
};

/// Options of a type known at run time only (a planner chosen by name): a T and its schema.
class OptionSet {
 public:
  OptionSet() = default;
  template <typename T>
  static OptionSet of(Schema<T> schema, T values = T{}) {
    OptionSet s;
    auto holder = std::make_shared<Holder<T>>(std::move(schema), std::move(values));
    s.impl_ = holder;
    return s;
  }

  bool empty() const { return !impl_; }
  const std::vector<Field>& fields() const { return impl_->fields(); }
  const Field* find(std::string_view name) const;
  Value get(const Field& field) const { return field.get(impl_->data()); }
  /// Sets one option (range and type checked); nullopt on success, else why not.
  std::optional<std::string> set(const Field& field, const Value& value) {
    detach();
    return field.set(impl_->data(), value);
  }
  std::optional<std::string> check() const { return impl_->check(); }
  /// A copy that does not share its values with this one.
  OptionSet clone() const {
    OptionSet s;
    if (impl_) s.impl_ = impl_->clone();
    return s;
  }
  /// The values, when they are a T (else std::logic_error).
  template <typename T>
  const T& as() const {
    auto* h = dynamic_cast<const Holder<T>*>(impl_.get());
    if (h == nullptr) throw std::logic_error("OptionSet::as: options of another type");
    return h->values;
  }

 private:
  struct Base {
    virtual ~Base() = default;
    virtual const std::vector<Field>& fields() const = 0;
    virtual void* data() = 0;
    virtual const void* data() const = 0;
    virtual std::optional<std::string> check() const = 0;
    virtual std::shared_ptr<Base> clone() const = 0;
  };
  template <typename T>
  struct Holder final : Base {
    Holder(Schema<T> s, T v) : schema(std::move(s)), values(std::move(v)) {}
    const std::vector<Field>& fields() const override { return schema.fields(); }
    void* data() override { return &values; }
    const void* data() const override { return &values; }
    std::optional<std::string> check() const override { return schema.check(values); }
    std::shared_ptr<Base> clone() const override { return std::make_shared<Holder<T>>(*this); }
    Schema<T> schema;
    T values;
  };
  void detach() {
    if (impl_.use_count() > 1) impl_ = impl_->clone();
  }
  std::shared_ptr<Base> impl_;
};

inline const Field* OptionSet::find(std::string_view name) const {
  for (const Field& f : fields()) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

}  // namespace vantage::options
