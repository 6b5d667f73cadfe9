#version 330 core
in vec3 vViewPos;
in vec3 vNormal;
in vec3 vColour;

uniform int uMode;          // 0 flat, 1 smooth, 2 wireframe edges, 3 hidden-line fill
uniform vec3 uWireColour;
uniform vec3 uBackground;
out vec4 fragColour;

void main() {
    if (uMode >= 2) {
        fragColour = vec4(uMode == 2 ? uWireColour : uBackground, 1.0);
        return;
    }
    // flat: the face normal from screen-space derivatives; smooth: interpolated
    vec3 n = uMode == 0 ? normalize(cross(dFdx(vViewPos), dFdy(vViewPos))) : normalize(vNormal);
    vec3 toEye = normalize(-vViewPos);
    if (dot(n, toEye) < 0.0) n = -n;               // two-sided headlight
    float diffuse = max(dot(n, toEye), 0.0);
    float specular = pow(max(dot(reflect(-toEye, n), toEye), 0.0), 40.0);
    vec3 base = gl_FrontFacing ? vColour : vColour * vec3(0.75, 0.6, 0.6);   // back faces reddish
    fragColour = vec4(base * (0.2 + 0.75 * diffuse) + 0.25 * specular, 1.0);
}
