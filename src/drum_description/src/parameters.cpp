#include "drum_description/parameters.h"

#include <cmath>
#include <set>
#include <utility>

namespace drum_description
{
namespace
{

// x, unless it is not finite or lies outside [lo, hi]; `where` names the parameter.
template <typename T>
T inRange(const std::string& where, T x, T lo, T hi)
{
  if (!std::isfinite(static_cast<double>(x)) || x < lo || x > hi)
    throw ParameterError(where + " = " + std::to_string(x) + " must lie in [" + std::to_string(lo) + ", " +
                         std::to_string(hi) + "]");
  return x;
}

}  // namespace

Parameters::Parameters(std::map<std::string, ParameterValue> values, std::string ns)
  : values_(std::move(values))
  , ns_(std::move(ns))
{
}

const ParameterValue* Parameters::find(const std::string& name) const
{
  const auto it = values_.find(name);
  return it == values_.end() ? nullptr : &it->second;
}

double Parameters::number(const std::string& name, double fallback, double lo, double hi) const
{
  const ParameterValue* v = find(name);
  if (!v)
    return fallback;
  double x;
  if (const double* d = std::get_if<double>(v))
    x = *d;
  else if (const int* i = std::get_if<int>(v))
    x = *i;
  else
    throw ParameterError(where(name) + " must be a number");
  return inRange(where(name), x, lo, hi);
}

int Parameters::integer(const std::string& name, int fallback, int lo, int hi) const
{
  const int* x = typed<int>(name, "an integer");
  return x ? inRange(where(name), *x, lo, hi) : fallback;
}

bool Parameters::flag(const std::string& name, bool fallback) const
{
  const bool* x = typed<bool>(name, "true or false");
  return x ? *x : fallback;
}

std::string Parameters::text(const std::string& name, const std::string& fallback) const
{
  const std::string* x = typed<std::string>(name, "a string");
  return x ? *x : fallback;
}

std::vector<std::string> Parameters::texts(const std::string& name) const
{
  const auto* x = typed<std::vector<std::string>>(name, "a list of strings");
  return x ? *x : std::vector<std::string>();
}

std::string Parameters::requiredText(const std::string& name, const std::string& hint) const
{
  const ParameterValue* v = find(name);
  const std::string* x = v ? std::get_if<std::string>(v) : nullptr;
  if (!x)
    throw ParameterError(where(name) + " is missing or not a string (" + hint + ")");
  return *x;
}

std::vector<std::string> Parameters::children(const std::string& name) const
{
  const std::string prefix = name + "/";
  std::set<std::string> names;
  for (auto it = values_.lower_bound(prefix); it != values_.end() && it->first.compare(0, prefix.size(), prefix) == 0;
       ++it)
    names.insert(it->first.substr(prefix.size(), it->first.find('/', prefix.size()) - prefix.size()));
  return { names.begin(), names.end() };
}

std::string Parameters::resolve(const std::string& name) const
{
  if (!name.empty() && name[0] == '/')
    return name;
  return (ns_.empty() || ns_.back() != '/' ? ns_ + "/" : ns_) + name;
}

}  // namespace drum_description
