// Shared by `record_receivers` and `accumulate_ppv`: the state after `update` (bind group 1)
// and the nodal velocity at t_n from it.

@group(1) @binding(0) var<storage, read> u_next_x: array<f32>;
@group(1) @binding(1) var<storage, read> u_next_y: array<f32>;
@group(1) @binding(2) var<storage, read> u_next_z: array<f32>;
@group(1) @binding(3) var<storage, read> u_prev_x: array<f32>;
@group(1) @binding(4) var<storage, read> u_prev_y: array<f32>;
@group(1) @binding(5) var<storage, read> u_prev_z: array<f32>;

fn node_velocity(node: u32, inv_two_dt: f32) -> vec3<f32> {
    return central_velocity(
        vec3<f32>(u_next_x[node], u_next_y[node], u_next_z[node]),
        vec3<f32>(u_prev_x[node], u_prev_y[node], u_prev_z[node]),
        inv_two_dt);
}
