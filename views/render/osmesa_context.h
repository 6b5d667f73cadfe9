// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// A headless OpenGL 3.3 core context on OSMesa (llvmpipe) rendering into
/// memory. Kept behind this small interface so another provider (EGL
/// surfaceless, OSMesa's likely successor) can replace it.

#include "gl_functions.h"
#include "views/camera.h"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace surfel::render {

class OffscreenContext {
public:
    ~OffscreenContext();
    /// Creates and makes current a context of w x h pixels.
    bool create(int width, int height, std::string* error);
    static void* getProcAddress(const char* name, void* user);
    /// RGBA8 pixels, top row first.
    std::vector<std::uint8_t> pixels() const;
    int width() const { return m_width; }
    int height() const { return m_height; }

private:
    void* m_context = nullptr;
    std::vector<std::uint8_t> m_buffer;
    int m_width = 0, m_height = 0;
};

}  // namespace surfel::render

namespace surfel::render {

struct RenderScene;
enum class RenderMode;

/// Renders one image headless: a fresh context, the renderer, RGBA8 pixels
/// (top row first) of camera.width x camera.height.
bool renderOffscreen(const RenderScene& scene, const views::Camera& camera, RenderMode mode,
                     std::vector<std::uint8_t>& rgba, std::string* error);

}  // namespace surfel::render
