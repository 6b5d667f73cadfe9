#version 330 core
// Instanced particle icons: points, axes (three segments along the frame)
// and discs (a square in the tangent plane cut round by the fragment shader,
// two triangles a disc where a 16-triangle fan made 100,000 discs
// vertex-bound on a software rasteriser), paper Figure 4a/b.
layout(location = 0) in vec3 aLocal;        // icon geometry in the particle frame, units of r0
layout(location = 1) in vec3 aLocalColour;  // per icon vertex (axes: x red, y green, z blue)
layout(location = 2) in vec3 iPosition;
layout(location = 3) in vec4 iQuat;         // local -> world, (x, y, z, w)
layout(location = 4) in vec3 iColour;

uniform mat4 uView;
uniform mat4 uProj;
uniform float uScale;        // r0
uniform float uPointSize;
uniform int uUseLocalColour;

out vec3 vColour;
out vec3 vNormalView;
out vec2 vLocal;             // icon coordinates in the tangent plane, units of r0

vec3 rotate(vec4 q, vec3 v) {
    return v + 2.0 * cross(q.xyz, cross(q.xyz, v) + q.w * v);
}

void main() {
    vec3 world = iPosition + rotate(iQuat, aLocal * uScale);
    vec4 viewPos = uView * vec4(world, 1.0);
    gl_Position = uProj * viewPos;
    gl_PointSize = uPointSize;
    vColour = uUseLocalColour == 1 ? mix(aLocalColour, iColour, 0.25) : iColour;
    vNormalView = mat3(uView) * rotate(iQuat, vec3(0.0, 0.0, 1.0));
    vLocal = aLocal.xy;
}
