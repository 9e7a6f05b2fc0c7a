// Reading SVG output in tests (tinyxml2): parsing and finding elements by name and class.
#pragma once

#include <tinyxml2.h>

#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace amflat::testing {

// Parses the SVG. Failures throw, which fails the calling test without crashing the rest.
inline std::unique_ptr<tinyxml2::XMLDocument> parse(const std::string& svg) {
  auto doc = std::make_unique<tinyxml2::XMLDocument>();
  if (doc->Parse(svg.c_str(), svg.size()) != tinyxml2::XML_SUCCESS || !doc->RootElement())
    throw std::runtime_error(std::string("not well-formed XML: ") + doc->ErrorStr());
  return doc;
}

inline std::string class_of(const tinyxml2::XMLElement* e) {
  const char* c = e->Attribute("class");
  return c ? c : "";
}

// All descendants named `name` (any name when empty; of class `cls` unless empty), in
// document order.
inline std::vector<const tinyxml2::XMLElement*> find_all(const tinyxml2::XMLElement* root, const std::string& name,
                                                         const std::string& cls = "") {
  std::vector<const tinyxml2::XMLElement*> found;
  std::function<void(const tinyxml2::XMLElement*)> visit = [&](const tinyxml2::XMLElement* e) {
    for (const tinyxml2::XMLElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
      if ((name.empty() || name == c->Name()) && (cls.empty() || class_of(c) == cls)) found.push_back(c);
      visit(c);
    }
  };
  visit(root);
  return found;
}

inline const tinyxml2::XMLElement* find_one(const tinyxml2::XMLElement* root, const std::string& name,
                                            const std::string& cls = "") {
  if (!root) throw std::runtime_error("find_one: no parent element");
  const auto all = find_all(root, name, cls);
  if (all.size() != 1)
    throw std::runtime_error("expected one <" + name + "> of class '" + cls + "', found " + std::to_string(all.size()));
  return all.front();
}

}  // namespace amflat::testing
