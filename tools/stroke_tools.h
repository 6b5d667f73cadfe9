// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The brush strokes (stroke_tools.cpp): Cut, Crease and Heat.
#include "tool.h"

#include <memory>

namespace surfel::tools {

std::unique_ptr<Tool> makeCutTool();
std::unique_ptr<Tool> makeCreaseTool();
std::unique_ptr<Tool> makeHeatTool();

}  // namespace surfel::tools
