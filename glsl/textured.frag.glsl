#version 330 core
// Plain diffuse texture, no lighting.
in vec2 texCoord;
layout (location = 0) out vec4 fragcolor;

uniform sampler2D diffuse;

void main()
{
    fragcolor = texture(diffuse, texCoord);
}
