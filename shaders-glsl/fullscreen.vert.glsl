#version 460
// One triangle that covers the viewport (vertices at clip (-1,-1), (3,-1), (-1,3)): no vertex
// buffer, and no diagonal seam as with two triangles.

void main() {
    vec2 corner = vec2((gl_VertexIndex << 1) & 2, gl_VertexIndex & 2);
    gl_Position = vec4(corner * 2.0 - 1.0, 0.0, 1.0);
}
