#version 330 core
// Explosion effect, stage 3: the generated rock texture, unlit.
in vec2 texCoord;
layout (location = 0) out vec4 fragcolor;

uniform sampler2D diffuse;

void main()
{
    fragcolor = texture(diffuse, texCoord);
}
