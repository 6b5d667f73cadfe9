// SPDX-License-Identifier: GPL-3.0-or-later
#include "osmesa_context.h"

#include <GL/osmesa.h>
#include <cstring>

namespace surfel::render {

OffscreenContext::~OffscreenContext() {
    if (m_context) OSMesaDestroyContext(static_cast<OSMesaContext>(m_context));
}

bool OffscreenContext::create(int width, int height, std::string* error) {
    if (width < 1 || height < 1 || width > 8192 || height > 8192) {
        if (error) *error = "image size must lie in 1..8192 pixels";
        return false;
    }
    const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24, OSMESA_STENCIL_BITS, 0,
                           OSMESA_ACCUM_BITS, 0, OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION, 3, OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
    OSMesaContext ctx = OSMesaCreateContextAttribs(attribs, nullptr);
    if (!ctx) {
        if (error) *error = "OSMesa could not create an OpenGL 3.3 core context";
        return false;
    }
    m_context = ctx;
    m_width = width;
    m_height = height;
    m_buffer.assign(std::size_t(width) * height * 4, 0);
    if (!OSMesaMakeCurrent(ctx, m_buffer.data(), GL_UNSIGNED_BYTE, width, height)) {
        if (error) *error = "OSMesa could not make the context current";
        return false;
    }
    return true;
}

void* OffscreenContext::getProcAddress(const char* name, void*) {
    return reinterpret_cast<void*>(OSMesaGetProcAddress(name));
}

std::vector<std::uint8_t> OffscreenContext::pixels() const {
    if (auto finish = reinterpret_cast<void (*)()>(OSMesaGetProcAddress("glFinish"))) finish();
    // OSMesa's buffer starts with the bottom row
    std::vector<std::uint8_t> out(m_buffer.size());
    const std::size_t row = std::size_t(m_width) * 4;
    for (int y = 0; y < m_height; ++y)
        std::memcpy(&out[std::size_t(y) * row], &m_buffer[std::size_t(m_height - 1 - y) * row], row);
    return out;
}

}  // namespace surfel::render

#include "renderer.h"

namespace surfel::render {

bool renderOffscreen(const RenderScene& scene, const views::Camera& camera, RenderMode mode,
                     std::vector<std::uint8_t>& rgba, std::string* error) {
    OffscreenContext context;
    if (!context.create(camera.width, camera.height, error)) return false;
    Renderer renderer;
    if (!renderer.initialize(&OffscreenContext::getProcAddress, nullptr, error)) return false;
    renderer.draw(scene, camera, mode);
    rgba = context.pixels();
    renderer.release();
    return true;
}

}  // namespace surfel::render
