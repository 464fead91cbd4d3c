// Shared by `record_receivers` and `accumulate_ppv`: the state after `update` (bind group 1,
// u_{n+1} and u_n) and the nodal velocity at t_{n+1/2} from it.

@group(1) @binding(0) var<storage, read> u_new_x: array<f32>;
@group(1) @binding(1) var<storage, read> u_new_y: array<f32>;
@group(1) @binding(2) var<storage, read> u_new_z: array<f32>;
@group(1) @binding(3) var<storage, read> u_old_x: array<f32>;
@group(1) @binding(4) var<storage, read> u_old_y: array<f32>;
@group(1) @binding(5) var<storage, read> u_old_z: array<f32>;

fn node_velocity(node: u32, inv_dt: f32) -> vec3<f32> {
    return step_velocity(
        vec3<f32>(u_new_x[node], u_new_y[node], u_new_z[node]),
        vec3<f32>(u_old_x[node], u_old_y[node], u_old_z[node]),
        inv_dt);
}
