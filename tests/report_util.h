// What the report tests share: the page's values with a JSON pointer, and the
// numbers of result.json as the page prints them.
#pragma once

#include <regex>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "io/report/html.h"
#include "scratch.h"

namespace hinfdob::testing {

inline std::string ExampleSpec() { return std::string(HINFDOB_SOURCE_DIR) + "/examples/tailsitter_xc.json"; }

struct PageValue {
  std::string pointer, text;
  int digits = 6;
};

/// Every <td ... data-pointer="P" data-digits="D">TEXT</td> of a page (or of
/// the DOM Chromium dumps: attributes in the order the page writes them).
inline std::vector<PageValue> PageValues(const std::string& html) {
  std::vector<PageValue> v;
  static const std::regex cell("data-pointer=\"([^\"]*)\" data-digits=\"([0-9]+)\"[^>]*>([^<]*)<");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), cell); it != std::sregex_iterator(); ++it)
    v.push_back({(*it)[1], (*it)[3], std::stoi((*it)[2])});
  return v;
}

/// The text the page must show for the value at `pointer` of `source`: the
/// number with its digits (the unit after a no-break space), a string as it is.
inline std::string ExpectedText(const nlohmann::json& source, const std::string& pointer, int digits) {
  const nlohmann::json::json_pointer p(pointer);
  if (!source.contains(p)) return "<missing " + pointer + ">";
  const nlohmann::json& v = source.at(p);
  if (v.is_string()) return v.get<std::string>();
  if (v.is_boolean()) return v.get<bool>() ? "yes" : "no";
  if (!v.is_number()) return "";
  return io::FormatValue(v.get<double>(), digits);
}

/// The number part of a cell's text (before the unit's no-break space).
inline std::string NumberPart(const std::string& text) {
  const size_t nb = text.find("&nbsp;");
  const size_t u = text.find("\xC2\xA0");
  return text.substr(0, std::min(nb, u));
}

}  // namespace hinfdob::testing
