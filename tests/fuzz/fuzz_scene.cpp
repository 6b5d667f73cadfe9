// SPDX-License-Identifier: GPL-3.0-or-later
// libFuzzer target: the scene reader. Any input must parse or throw
// SceneError; a scene that parses must write back to bytes that parse to the
// same scene, and a small one must take a solver step without a crash and
// without leaving a NaN in the world.
#include "model/io/scene_file.h"

#include <cstdint>
#include <cstdlib>

using namespace surfel::model;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    World w;
    try {
        w = io::parseScene(QByteArray(reinterpret_cast<const char*>(data), qsizetype(size)), "fuzz.surfel");
    } catch (const io::SceneError&) {
        return 0;
    }
    const QByteArray again = io::serializeScene(w);
    if (io::serializeScene(io::parseScene(again, "again.surfel")) != again) std::abort();   // not a fixed point
    if (w.particles().size() <= 64) {
        Params p = w.params();
        p.threads = 1;
        if (!w.setParams(p).empty()) std::abort();   // a parsed scene has valid parameters
        const StepResult r = w.step();
        const ParticleSet& s = w.particles();
        for (int i = 0; i < s.size(); ++i)
            if (!s.p[i].allFinite() || !s.q[i].coeffs().allFinite()) {
                if (r.ok) std::abort();   // NaN left in the world without a report
            }
    }
    return 0;
}
