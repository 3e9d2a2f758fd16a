#version 330 core
// Head vertex shader: morph targets (deltas in a texture buffer, [target][vertex] x
// (position, normal)), then linear-blend skinning with 4 joints per vertex (joint matrices in
// a texture buffer, 4 texels each, so any joint count fits).
layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec3 aNormal;
layout(location = 2) in vec2 aUv;
layout(location = 3) in uvec4 aJoints;
layout(location = 4) in vec4 aWeights;

uniform mat4 uViewProjection;
uniform mat4 uView;
uniform mat4 uModel;            // an unskinned primitive's node transform
uniform bool uSkinned;
uniform samplerBuffer uJointMatrices;
uniform int uJointBase;
uniform samplerBuffer uMorphDeltas;
uniform int uMorphVertexCount;
uniform int uMorphCount;        // active targets only (non-zero weight)
uniform int uMorphTarget[8];
uniform float uMorphWeight[8];

out vec3 vViewPosition;
out vec3 vViewNormal;
out vec2 vUv;
out vec3 vLocalPosition;        // morphed, before skinning: where on an eyeball (head.frag's iris)

mat4 jointMatrix(uint j) {
    int b = (uJointBase + int(j)) * 4;
    return mat4(texelFetch(uJointMatrices, b), texelFetch(uJointMatrices, b + 1),
                texelFetch(uJointMatrices, b + 2), texelFetch(uJointMatrices, b + 3));
}

void main() {
    vec3 p = aPosition;
    vec3 n = aNormal;
    for (int i = 0; i < uMorphCount; ++i) {
        int b = (uMorphTarget[i] * uMorphVertexCount + gl_VertexID) * 2;
        p += uMorphWeight[i] * texelFetch(uMorphDeltas, b).xyz;
        n += uMorphWeight[i] * texelFetch(uMorphDeltas, b + 1).xyz;
    }
    mat4 m = uModel;
    if (uSkinned) {
        m = aWeights.x * jointMatrix(aJoints.x) + aWeights.y * jointMatrix(aJoints.y) +
            aWeights.z * jointMatrix(aJoints.z) + aWeights.w * jointMatrix(aJoints.w);
    }
    vec4 world = m * vec4(p, 1.0);
    vViewPosition = (uView * world).xyz;
    // Rigid joints and uniform scale: the upper 3x3 transforms normals well enough.
    vViewNormal = mat3(uView) * (mat3(m) * n);
    vUv = aUv;
    vLocalPosition = p;
    gl_Position = uViewProjection * world;
}
