#pragma once
// An explicit registry of named implementations, filled by RegisterBuiltinTrackers /
// RegisterBuiltinMeasures one line per implementation (no static self-registration: it
// silently vanishes when linked from a static library).

#include <algorithm>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "framework/util/errors.h"

namespace hemiface {

template <typename Interface, typename Config>
class Registry {
 public:
  using Factory = std::function<std::unique_ptr<Interface>(const Config&)>;
  struct Entry {
    std::string name;
    std::string description;  // one line, shown by `hemiface list`
    Factory create;
  };

  // `kind` names what is registered ("tracker", "measure") in error messages.
  explicit Registry(std::string kind) : kind_(std::move(kind)) {}

  void Add(std::string name, std::string description, Factory create) {
    entries_.push_back({std::move(name), std::move(description), std::move(create)});
    std::sort(entries_.begin(), entries_.end(),
              [](const Entry& a, const Entry& b) { return a.name < b.name; });
  }

  bool Contains(const std::string& name) const { return FindOrNull(name) != nullptr; }

  // Throws Error(kUsage) "unknown tracker 'aan'; known: aam, asm, dlib, replay".
  const Entry& Get(const std::string& name) const {
    if (const Entry* e = FindOrNull(name)) return *e;
    throw Error(ErrorKind::kUsage, "unknown " + kind_ + " '" + name + "'; known: " + KnownNames());
  }

  std::string KnownNames() const {
    std::string names;
    for (const Entry& e : entries_) names += (names.empty() ? "" : ", ") + e.name;
    return names;
  }

  const std::vector<Entry>& entries() const { return entries_; }

 private:
  const Entry* FindOrNull(const std::string& name) const {
    for (const Entry& e : entries_)
      if (e.name == name) return &e;
    return nullptr;
  }

  std::string kind_;
  std::vector<Entry> entries_;
};

}  // namespace hemiface
