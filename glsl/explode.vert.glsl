#version 330 core
// Explosion effect, stage 1: world-space positions for the geometry shader.
layout (location = 0) in vec3 VertexPosition;
layout (location = 1) in vec2 VertexTexCoord;

out VS_OUT {
    vec2 texCoords;
} vs_out;

uniform mat4 model;

void main()
{
    vs_out.texCoords = VertexTexCoord;
    gl_Position = model * vec4(VertexPosition, 1.0);  // world space; projected in the geometry shader
}
