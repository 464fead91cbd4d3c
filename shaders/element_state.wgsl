// Shared by `internal_forces` and `spectral_forces` (prepended by `solver::gpu::shaders`):
// the state they read (bind group 1: u_n, u_{n-1}, f_int) and the lagged-velocity damping
// input w = u_n + (beta/dt)(u_n - u_{n-1}) at one node.

@group(1) @binding(0) var<storage, read> u_cur_x: array<f32>;
@group(1) @binding(1) var<storage, read> u_cur_y: array<f32>;
@group(1) @binding(2) var<storage, read> u_cur_z: array<f32>;
@group(1) @binding(3) var<storage, read> u_prev_x: array<f32>;
@group(1) @binding(4) var<storage, read> u_prev_y: array<f32>;
@group(1) @binding(5) var<storage, read> u_prev_z: array<f32>;
@group(1) @binding(6) var<storage, read_write> f_int_x: array<f32>;
@group(1) @binding(7) var<storage, read_write> f_int_y: array<f32>;
@group(1) @binding(8) var<storage, read_write> f_int_z: array<f32>;

fn damped_input(node: u32, beta_dt: f32) -> vec3<f32> {
    let un = vec3<f32>(u_cur_x[node], u_cur_y[node], u_cur_z[node]);
    let up = vec3<f32>(u_prev_x[node], u_prev_y[node], u_prev_z[node]);
    return un + beta_dt * (un - up);
}
