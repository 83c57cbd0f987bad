#pragma once
// Declares options::Schema for the headers of options structs, which declare
//   static const options::Schema<FooOptions>& schema();
// beside validate() and define it (including vantage/base/options.hpp) in their .cpp.

namespace vantage::options {
template <typename T>
class Schema;
}  // namespace vantage::options
