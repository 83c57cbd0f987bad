#include <vantage/node.hpp>
// A library that includes the framework and declares a parameter itself.
int f(vantage::Node& n) { return n.declare_parameter<int>("x", 1); }
