#pragma once
// The scope's page (scope/scope.html, scope.js, scope.css), compiled into comanip-can by
// scope_embed.cmake: the tool serves it with nothing installed beside it.
#include <cstddef>
#include <string_view>
#include <vector>

namespace comanip::can_tool {

struct ScopeAsset {
  std::string_view name;  // "scope.html"
  const char* data;
  std::size_t size;
};
const std::vector<ScopeAsset>& scope_assets();

}  // namespace comanip::can_tool
