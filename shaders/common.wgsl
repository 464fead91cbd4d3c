// Shared by every pass of the soil time step (prepended to each pass file by
// `solver::gpu::shaders`). Node vectors are structure-of-arrays: one binding per
// displacement component, index = node.

// Per-step values of the current chunk, bound with a dynamic offset (one slot per step).
struct StepParams {
    // Step index inside the current chunk of load history and receiver records.
    step_in_chunk: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
}

// Thread index of a 2D dispatch: grids larger than 65535 workgroups wrap into y.
fn thread_index(gid: vec3<u32>, groups: vec3<u32>, workgroup_size: u32) -> u32 {
    return gid.x + gid.y * groups.x * workgroup_size;
}

// Velocity at t_{n+1/2} = (n + 1/2) dt, the central difference of u_{n+1} and u_n.
fn step_velocity(u_new: vec3<f32>, u_old: vec3<f32>, inv_dt: f32) -> vec3<f32> {
    return (u_new - u_old) * inv_dt;
}
