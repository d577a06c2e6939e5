// The pixel's samples where the pattern only turns the set (decorrelation "none" and "tile4"):
// each estimator's points, read from the buffers and turned by the jitter's rotation about the
// axis. A shader holds this file or samples_shifted.wgsl, and calls the accessors of its
// estimator. CPU twin: `cpu::decorrelate::PixelSamples` and `ray_point` without the shifts.

fn disk_point(i: u32, j: Jitter) -> vec2<f32> {
    return turn(samples[i].disk, j.rotation);
}

fn containment_radius(i: u32, j: Jitter) -> f32 {
    return samples[i].radius;
}

fn ball_point(i: u32, j: Jitter) -> vec3<f32> {
    let b = samples[i].ball;
    return vec3<f32>(turn(b.xy, j.rotation), b.z);
}

fn ray_point(i: u32, j: Jitter) -> vec2<f32> {
    return turn(ray_dirs[i].xy, j.rotation);
}
