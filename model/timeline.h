// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// A scripted sequence of solid motions and tool actions, replayed step by
/// step so a scene of one of the paper's figures plays the same headless
/// (`surfel run`) and in the editor (Simulation > Play Timeline).

#include "solids.h"

#include <cstdint>
#include <vector>

namespace surfel::model {

/// Where a solid is at a step; between two keys of one solid the pose is
/// interpolated (position linearly, frame by slerp).
struct SolidKey {
    std::uint32_t solid = 0;
    std::uint64_t step = 0;
    Vec3 position = Vec3::Zero();
    Quat frame = Quat::Identity();
};

enum class ActionKind {
    Heat,        ///< particles in the region are raised to `amount`
    Crease,      ///< particles in the region become unoriented
    Uncrease,
    Pin,         ///< particles in the region are fixed
    Unpin,
    Erase,       ///< particles in the region are deleted
    Activate,    ///< solid `solid` starts acting
    Deactivate,  ///< solid `solid` stops acting
};

const char* toString(ActionKind k);
bool parseActionKind(const std::string& s, ActionKind& out);

/// A tool action at one step. The region is a shape (its role is ignored);
/// Activate and Deactivate use `solid` instead.
struct TimelineAction {
    std::uint64_t step = 0;
    ActionKind kind = ActionKind::Heat;
    Solid region;
    double amount = 1;
    std::uint32_t solid = 0;
};

struct Timeline {
    std::vector<SolidKey> keys;
    std::vector<TimelineAction> actions;
    std::uint64_t length = 0;   ///< steps to play at least (time to settle after the last event)

    bool empty() const { return keys.empty() && actions.empty() && length == 0; }
    /// The last step at which anything happens.
    std::uint64_t end() const;
    /// Pose of a solid at a step from its keys; false when it has none.
    bool poseAt(std::uint32_t solid, std::uint64_t step, Vec3& position, Quat& frame) const;
};

}  // namespace surfel::model
