//! Multibody train in the vertical plane, per rail: every car body and bogie bounces and
//! pitches, every wheelset bounces; primary (wheelset-bogie) and secondary (bogie-body)
//! suspensions are springs with parallel viscous dampers. Defects are identical and in phase
//! on both rails, so one rail carries half of every mass, inertia, stiffness and damping.

use super::config::{CarConfig, GRAVITY};

/// A suspension element: relative displacement `sum(coef * u[dof])`, spring `k`, damper `c`.
#[derive(Debug, Clone)]
pub struct Link {
    /// Stiffness in N/m.
    pub k: f64,
    /// Damping in N s/m.
    pub c: f64,
    /// (dof, coefficient) pairs giving the elongation.
    pub terms: Vec<(usize, f64)>,
}

/// One wheel on the modelled rail.
#[derive(Debug, Clone)]
pub struct Wheel {
    /// Vehicle dof of its wheelset's bounce.
    pub dof: usize,
    /// Position along x at t = 0 relative to the train's first axle (m, <= 0).
    pub offset: f64,
    /// Label, e.g. "HVBX#1 axle 2".
    pub label: String,
}

/// The assembled half-train (one rail), dofs numbered from 0.
#[derive(Debug, Clone)]
pub struct Vehicle {
    /// Label of each dof ("HVBX#1 body z", ...).
    pub labels: Vec<String>,
    /// Diagonal mass (kg or kg m^2) per dof.
    pub mass: Vec<f64>,
    /// Gravity load per dof (N, z up).
    pub gravity: Vec<f64>,
    /// Suspension elements.
    pub links: Vec<Link>,
    /// Wheels, leading first.
    pub wheels: Vec<Wheel>,
    /// Weight of the whole train on both rails (N).
    pub weight: f64,
    /// Distance from the first to the last axle (m).
    pub axle_span: f64,
}

impl Vehicle {
    /// Builds the half-train of `cars` (front to rear), each car front against the previous
    /// car's rear.
    pub fn new(cars: &[CarConfig]) -> Self {
        let mut v = Vehicle {
            labels: Vec::new(),
            mass: Vec::new(),
            gravity: Vec::new(),
            links: Vec::new(),
            wheels: Vec::new(),
            weight: 0.0,
            axle_span: 0.0,
        };
        let mut front = 0.0;
        let first_axle = cars.first().map_or(0.0, |c| c.axles[0]);
        for (n, car) in cars.iter().enumerate() {
            let name = format!("{}#{}", car.name, n + 1);
            let axle_x: Vec<f64> = car.axles.iter().map(|a| front - a).collect();
            let bogie_x = [0.5 * (axle_x[0] + axle_x[1]), 0.5 * (axle_x[2] + axle_x[3])];
            // Body centre of gravity assumed midway between the bogie pivots.
            let body_x = 0.5 * (bogie_x[0] + bogie_x[1]);
            let body = v.body(
                &name,
                "body",
                0.5 * car.body_mass,
                car.body_radius_of_gyration,
            );
            for (b, &bx) in bogie_x.iter().enumerate() {
                let bogie = v.body(
                    &name,
                    &format!("bogie {}", b + 1),
                    0.5 * car.bogie_mass,
                    car.bogie_radius_of_gyration,
                );
                v.links.push(Link {
                    k: 0.5 * car.secondary_stiffness,
                    c: 0.5 * car.secondary_damping,
                    terms: vec![(body, 1.0), (body + 1, bx - body_x), (bogie, -1.0)],
                });
                for a in 0..2 {
                    let ax = axle_x[2 * b + a];
                    let dof = v.dof(
                        format!("{name} wheelset {} z", 2 * b + a + 1),
                        0.5 * car.wheelset_mass,
                    );
                    v.links.push(Link {
                        k: 0.5 * car.primary_stiffness,
                        c: 0.5 * car.primary_damping,
                        terms: vec![(bogie, 1.0), (bogie + 1, ax - bx), (dof, -1.0)],
                    });
                    v.wheels.push(Wheel {
                        dof,
                        offset: ax + first_axle,
                        label: format!("{name} axle {}", 2 * b + a + 1),
                    });
                }
            }
            v.weight += (car.body_mass + 2.0 * car.bogie_mass + 4.0 * car.wheelset_mass) * GRAVITY;
            front -= car.length;
        }
        v.axle_span = v.wheels.last().map_or(0.0, |w| -w.offset);
        v
    }

    /// Number of dofs.
    pub fn dofs(&self) -> usize {
        self.mass.len()
    }

    fn dof(&mut self, label: String, mass: f64) -> usize {
        self.labels.push(label);
        self.mass.push(mass);
        self.gravity.push(-mass * GRAVITY);
        self.mass.len() - 1
    }

    /// Adds bounce and pitch dofs of a rigid body; returns the bounce dof (pitch is next).
    fn body(&mut self, car: &str, part: &str, mass: f64, gyration: f64) -> usize {
        let z = self.dof(format!("{car} {part} z"), mass);
        let pitch = self.dof(format!("{car} {part} pitch"), mass * gyration * gyration);
        self.gravity[pitch] = 0.0;
        z
    }
}
