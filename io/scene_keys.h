#pragma once
// The scene keys the registered modules declare, as the Markdown tables of configs/README.md
// (`mmsim keys`), so that the documentation is printed from the same declarations the strict
// reader reads, and a test checks that the file holds them unchanged.
#include <string>

namespace mmsim {

/// "materials", "sources" or "boundaries".
std::string sceneKeysTable(const std::string& where);

/// `text` with each generated block (between the markers that sceneKeysBlock writes) replaced by
/// the current tables.
std::string updateSceneKeyTables(const std::string& text);

/// The table of `where` between its begin and end markers.
std::string sceneKeysBlock(const std::string& where);

}  // namespace mmsim
