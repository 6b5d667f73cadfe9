// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Small helpers the tool files share (not part of the tool interface).
#include "tool.h"

namespace surfel::tools::helpers {

inline ToolParam number(const QString& key, const QString& label, double value, double lo, double hi, double step) {
    return {key, label, value, lo, hi, step, {}};
}

inline ToolParam choice(const QString& key, const QString& label, const QStringList& choices, int value = 0) {
    return {key, label, double(value), 0, double(choices.size() - 1), 1, choices};
}

/// The point under the pointer on the surface (depth from nearby particles).
inline Vec3 surfacePoint(const ToolContext& c, const Pointer& p) {
    const model::SnapshotPtr s = c.snapshot();
    return c.surfacePoint(s.get(), p.x, p.y);
}

inline double r0Of(const ToolContext& c) {
    const model::SnapshotPtr s = c.snapshot();
    return s ? s->params.r0 : 1.0;
}

}  // namespace surfel::tools::helpers
