// SPDX-License-Identifier: GPL-3.0-or-later
#include "gl_functions.h"

namespace surfel::render {

bool GlFunctions::load(GetProcAddress getProc, void* user, std::string* missing) {
#define SURFEL_GL_LOAD(type, fn)                                           \
    fn = reinterpret_cast<type>(getProc("gl" #fn, user));                  \
    if (!fn) {                                                             \
        if (missing) *missing = "gl" #fn;                                  \
        return false;                                                      \
    }
    SURFEL_GL_FUNCTIONS(SURFEL_GL_LOAD)
#undef SURFEL_GL_LOAD
    return true;
}

}  // namespace surfel::render
