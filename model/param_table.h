// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// The one list of a world's parameters by name. The scene file reads and
/// writes them by it, the World dock builds its boxes from it and
/// `surfel info` prints from it, so a key is written once. Which values are
/// valid is Params::problems' to say, not the table's.
///
/// Three parameters are not plain numbers and stay with their readers: the
/// two kinds (`spacing`, `integrator`, named by toString/parse*) and
/// `gravity`, a vector.

#include "params.h"

#include <string_view>
#include <vector>

namespace surfel::model {

struct ParamDef {
    enum class Type { Number, Integer, Switch };

    const char* key;     ///< scene key; the dock's box is named param.<key>
    Type type;
    double& (*number)(Params&) = nullptr;   ///< set for Type::Number
    int& (*integer)(Params&) = nullptr;     ///< set for Type::Integer
    bool& (*flag)(Params&) = nullptr;       ///< set for Type::Switch

    /// The World dock shows the parameter when it has a label.
    const char* label = nullptr;   ///< with its unit
    double step = 0;               ///< a number box's arrow step
    int decimals = 4;              ///< digits a number box shows
    const char* text = nullptr;    ///< a switch's text beside its box
    const char* tip = nullptr;     ///< tooltip
    bool summary = false;          ///< `surfel info` prints it

    bool inDock() const { return label != nullptr; }
    /// The value as a number (a switch is 0 or 1).
    double get(const Params& p) const;
    /// Sets the value; an integer takes v rounded, a switch v != 0.
    void set(Params& p, double v) const;
};

/// Every parameter but the three above, grouped as the dock lists them.
const std::vector<ParamDef>& paramTable();
/// The entry of a key, or nullptr.
const ParamDef* findParam(std::string_view key);

}  // namespace surfel::model
