// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The Stretch tool (stretch_tool.cpp): pull the surface out with a soft falloff.
#include "tool.h"

#include <memory>

namespace surfel::tools {

std::unique_ptr<Tool> makeStretchTool();

}  // namespace surfel::tools
