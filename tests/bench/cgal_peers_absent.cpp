// SPDX-License-Identifier: GPL-3.0-or-later
// Built when CGAL is not installed: the peers report that they did not run.
#include "cgal_peers.h"

namespace surfel::bench {

namespace {
PeerResult absent() {
    PeerResult r;
    r.error = "CGAL is not installed (apt install libcgal-dev)";
    return r;
}
}  // namespace

bool havePeers() { return false; }
PeerResult poisson(const std::vector<model::Vec3>&, const std::vector<model::Vec3>&) { return absent(); }
PeerResult advancingFront(const std::vector<model::Vec3>&) { return absent(); }

}  // namespace surfel::bench
