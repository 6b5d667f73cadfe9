// SPDX-License-Identifier: GPL-3.0-or-later
#include "timeline.h"

#include <algorithm>

namespace surfel::model {

namespace {
constexpr ActionKind kAllActions[] = {ActionKind::Heat,  ActionKind::Crease,   ActionKind::Uncrease,
                                      ActionKind::Pin,   ActionKind::Unpin,    ActionKind::Erase,
                                      ActionKind::Activate, ActionKind::Deactivate};
}

const char* toString(ActionKind k) {
    switch (k) {
    case ActionKind::Heat: return "heat";
    case ActionKind::Crease: return "crease";
    case ActionKind::Uncrease: return "uncrease";
    case ActionKind::Pin: return "pin";
    case ActionKind::Unpin: return "unpin";
    case ActionKind::Erase: return "erase";
    case ActionKind::Activate: return "activate";
    case ActionKind::Deactivate: return "deactivate";
    }
    return "?";
}

bool parseActionKind(const std::string& s, ActionKind& out) {
    for (ActionKind k : kAllActions)
        if (s == toString(k)) {
            out = k;
            return true;
        }
    return false;
}

std::uint64_t Timeline::end() const {
    std::uint64_t e = length;
    for (const SolidKey& k : keys) e = std::max(e, k.step);
    for (const TimelineAction& a : actions) e = std::max(e, a.step);
    return e;
}

bool Timeline::poseAt(std::uint32_t solid, std::uint64_t step, Vec3& position, Quat& frame) const {
    const SolidKey* before = nullptr;
    const SolidKey* after = nullptr;
    for (const SolidKey& k : keys) {
        if (k.solid != solid) continue;
        if (k.step <= step && (!before || k.step >= before->step)) before = &k;
        if (k.step >= step && (!after || k.step < after->step)) after = &k;
    }
    if (!before && !after) return false;
    if (!before) before = after;
    if (!after) after = before;
    if (after->step == before->step) {
        position = before->position;
        frame = before->frame;
        return true;
    }
    const double t = double(step - before->step) / double(after->step - before->step);
    position = (1 - t) * before->position + t * after->position;
    frame = before->frame.slerp(t, after->frame).normalized();
    return true;
}

}  // namespace surfel::model
