#version 330 core
// Studio lighting that shows the shape of a face: a warm key light high on the left, a cool
// fill low on the right, a rim light from behind, and a little sky/ground ambient. Lights are
// fixed to the camera so an orbiting view keeps the same modelling. Metallic-roughness base
// colour (factor x sRGB texture), Blinn-Phong specular with the shininess from roughness.
// Key direction etc. are in view space. Built with EYE_WHITE for the white of an eye: an iris
// and a pupil painted on it by the angle from the eye's forward axis, and a wet, glossy surface.
in vec3 vViewPosition;
in vec3 vViewNormal;
in vec2 vUv;
in vec3 vLocalPosition;

uniform vec4 uBaseColor;        // linear
uniform sampler2D uBaseColorTexture;  // sRGB internal format: sampled as linear (BASE_COLOR_TEXTURE builds only)
uniform float uMetallic;
uniform float uRoughness;
#ifdef EYE_WHITE
uniform vec3 uEyeCentre[2];     // the primitive's own space (render::eyeShape); the nearer one
uniform vec3 uIrisColour;       // linear
#endif

out vec4 fragColor;

void main() {
    vec3 N = normalize(vViewNormal);
    vec3 V = normalize(-vViewPosition);
    if (dot(N, V) < 0.0) N = -N;  // double-sided and inside surfaces
    vec4 base = uBaseColor;
#ifdef BASE_COLOR_TEXTURE
    base *= texture(uBaseColorTexture, vUv);
#endif
    float r = clamp(uRoughness, 0.05, 1.0);
#ifdef EYE_WHITE
    // A human iris is 11-12 mm across on a 24 mm eyeball: 0.45 rad from the front; the pupil a
    // third of that. Radial fibres and a dark limbal ring keep it from looking painted flat.
    vec3 centre = distance(vLocalPosition, uEyeCentre[0]) < distance(vLocalPosition, uEyeCentre[1]) ? uEyeCentre[0] : uEyeCentre[1];
    vec3 d = normalize(vLocalPosition - centre);
    float angle = acos(clamp(d.z, -1.0, 1.0));
    float aa = max(fwidth(angle), 1e-4);
    float iris = 1.0 - smoothstep(0.45 - aa, 0.45 + aa, angle);
    float pupil = 1.0 - smoothstep(0.16 - aa, 0.16 + aa, angle);
    float phi = atan(d.y, d.x);
    float fibres = 0.8 + 0.2 * sin(phi * 37.0 + 2.0 * sin(phi * 5.0));
    float limbus = smoothstep(0.30, 0.45, angle);
    vec3 irisColour = uIrisColour * fibres * mix(1.35, 0.45, limbus);
    base.rgb = mix(mix(base.rgb, irisColour, iris), vec3(0.015), pupil);
    r = min(r, 0.12);  // wet: a sharp glint of the key light
#endif
    vec3 albedo = base.rgb * (1.0 - uMetallic);
    vec3 f0 = mix(vec3(0.04), base.rgb, uMetallic);
    float shininess = clamp(2.0 / (r * r * r * r) - 2.0, 1.0, 512.0);

    // llvmpipe shades every pixel on the CPU: one specular highlight (the key's), diffuse fill
    // and rim, no per-light pow.
    const vec3 key = vec3(-0.5428, 0.5428, 0.6415);   // normalize(-0.55, 0.55, 0.65)
    const vec3 fill = vec3(0.8027, -0.1070, 0.5886);  // normalize(0.75, -0.10, 0.55)
    const vec3 rim = vec3(0.3376, 0.4341, -0.8349);   // normalize(0.35, 0.45, -0.85)
    float dKey = max(dot(N, key), 0.0);
    float spec = pow(max(dot(N, normalize(key + V)), 0.0), shininess) * (shininess + 8.0) / 25.0;
    vec3 c = vec3(1.00, 0.96, 0.90) * 1.35 * (albedo * dKey + f0 * spec * dKey);
    c += vec3(0.75, 0.82, 1.00) * 0.40 * albedo * max(dot(N, fill), 0.0);
    float edge = 1.0 - max(dot(N, V), 0.0);
    edge *= edge;
    c += (albedo + f0) * 0.9 * max(dot(N, rim), 0.0) * (0.3 + 0.7 * edge);
    c += albedo * mix(vec3(0.04, 0.035, 0.03), vec3(0.09, 0.10, 0.12), 0.5 + 0.5 * N.y);
    c += vec3(0.06) * edge * edge;   // the silhouette separates from the background
    c = c / (1.0 + c * 0.35);        // soft shoulder
    fragColor = vec4(sqrt(c), 1.0);  // gamma 2 (close to sRGB, cheaper on the CPU)
}
