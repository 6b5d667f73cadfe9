#version 330 core
// Particle icons: points, axes (three segments along the frame) and discs
// (a triangle in the tangent plane cut round by the fragment shader), paper
// Figure 4a/b. One plain draw of every icon's corners: gl_VertexID names the
// particle and the corner, and the particle's data are three texels of a
// buffer texture. (Instanced, a particle's one to six vertices went through
// llvmpipe's vertex stage apart from every other particle's: 100,000 points
// took 43 ms where 300,000 plain vertices take far less.)
uniform samplerBuffer uParticles;   // per particle: (position, 0), quaternion (x, y, z, w), (colour, 0)
uniform int uCorners;               // vertices per icon
uniform vec3 uCorner[6];            // icon geometry in the particle frame, units of r0
uniform vec3 uCornerColour[6];      // per corner (axes: x red, y green, z blue)
uniform int uUseLocalColour;

uniform mat4 uView;
uniform mat4 uProj;
uniform float uScale;               // r0
uniform float uPointSize;

out vec3 vColour;
out vec3 vNormalView;
out vec2 vLocal;                    // icon coordinates in the tangent plane, units of r0

vec3 rotate(vec4 q, vec3 v) {
    return v + 2.0 * cross(q.xyz, cross(q.xyz, v) + q.w * v);
}

void main() {
    int particle = gl_VertexID / uCorners;
    int corner = gl_VertexID - particle * uCorners;
    vec3 position = texelFetch(uParticles, 3 * particle).xyz;
    vec4 q = texelFetch(uParticles, 3 * particle + 1);
    vec3 colour = texelFetch(uParticles, 3 * particle + 2).xyz;
    vec3 local = uCorner[corner];

    vec4 viewPos = uView * vec4(position + rotate(q, local * uScale), 1.0);
    gl_Position = uProj * viewPos;
    gl_PointSize = uPointSize;
    vColour = uUseLocalColour == 1 ? mix(uCornerColour[corner], colour, 0.25) : colour;
    vNormalView = mat3(uView) * rotate(q, vec3(0.0, 0.0, 1.0));
    vLocal = local.xy;
}
