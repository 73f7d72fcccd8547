#version 330 core
// Explosion effect, stage 2: each triangle pushed along its world-space face normal by
// magnitude * (sin(time) + 1) / 2, time being the animation counter.
layout (triangles) in;
layout (triangle_strip, max_vertices = 3) out;

in VS_OUT {
    vec2 texCoords;
} gs_in[];

out vec2 texCoord;

uniform mat4 view;
uniform mat4 projection;
uniform float time;
uniform float magnitude;

vec3 faceNormal()
{
    vec3 a = gl_in[0].gl_Position.xyz - gl_in[1].gl_Position.xyz;
    vec3 b = gl_in[2].gl_Position.xyz - gl_in[1].gl_Position.xyz;
    vec3 n = cross(b, a);  // counter-clockwise triangles: outward
    float len = length(n);
    return len > 0.0 ? n / len : vec3(0.0);
}

void main()
{
    vec3 offset = faceNormal() * magnitude * ((sin(time) + 1.0) / 2.0);
    for (int i = 0; i < 3; i++) {
        texCoord = gs_in[i].texCoords;
        gl_Position = projection * view * vec4(gl_in[i].gl_Position.xyz + offset, 1.0);
        EmitVertex();
    }
    EndPrimitive();
}
