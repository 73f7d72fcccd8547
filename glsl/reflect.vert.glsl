#version 330 core
// Reflection effect, stage 1: world-space position and normal.
layout (location = 0) in vec3 VertexPosition;
layout (location = 2) in vec3 VertexNormal;

out vec3 worldPos;
out vec3 worldNormal;

uniform mat4 model;
uniform mat4 view;
uniform mat4 projection;

void main()
{
    vec4 world = model * vec4(VertexPosition, 1.0);
    worldPos = world.xyz;
    worldNormal = mat3(transpose(inverse(model))) * VertexNormal;
    gl_Position = projection * view * world;
}
