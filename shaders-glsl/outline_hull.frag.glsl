#version 460
// The inverted hull's coverage: 1 where the pushed-out back faces are the nearest surface.
layout(location = 0) out vec4 mask;

void main() {
    mask = vec4(1.0);
}
