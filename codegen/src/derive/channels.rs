//! The output channels (docs/outputs.md lists them) and the auxiliary channels of the criteria.

use super::head_restraint::Contact;
use super::{Builder, Chain, Channel, ChannelKind, V2};
use crate::expr::Id;

/// The output channels, in order.
#[derive(Default)]
struct Channels(Vec<Channel>);

impl Channels {
    /// A published channel.
    fn push(&mut self, name: impl Into<String>, kind: ChannelKind, expr: Id) {
        self.add(name.into(), kind, expr, false);
    }

    /// A channel for the criteria only.
    fn auxiliary(&mut self, name: impl Into<String>, kind: ChannelKind, expr: Id) {
        self.add(name.into(), kind, expr, true);
    }

    fn add(&mut self, name: String, kind: ChannelKind, expr: Id, auxiliary: bool) {
        self.0.push(Channel {
            name,
            kind,
            unit: kind.unit(),
            expr,
            auxiliary,
        });
    }
}

impl Builder<'_> {
    /// The output channels (docs/outputs.md lists them), then the auxiliary ones of the criteria.
    pub(super) fn channels(
        &mut self,
        chain: &Chain,
        velocity_product: &[V2],
        phi: &[Id],
        tau: &[Id],
        contact: Option<Contact>,
    ) -> Vec<Channel> {
        let model = self.model;
        let mut out = Channels::default();
        for (i, link) in model.links.iter().enumerate() {
            let deg = self.deg(chain.q[i]);
            out.push(format!("theta_{}", link.name), ChannelKind::Angle, deg);
        }
        for (j, pivot) in model.pivots.iter().enumerate() {
            let deg = self.deg(phi[j]);
            out.push(format!("phi_{}", pivot.name), ChannelKind::Angle, deg);
        }
        if let Some(h) = model.head() {
            out.push(
                "head_ang_acc",
                ChannelKind::AngularAcceleration,
                chain.qdd[model.bodies[h].link],
            );
        }
        let accelerations = self.point_accelerations(chain, velocity_product);
        self.pivot_load_channels(chain, &accelerations, tau, contact, &mut out);
        self.head_and_t1_channels(chain, &mut out);
        if let Some(contact) = contact {
            out.push("hr_force", ChannelKind::Force, contact.force);
            out.push("hr_contact", ChannelKind::Flag, contact.flag);
        }
        out.push("pulse", ChannelKind::Acceleration, chain.pulse);
        self.auxiliary_channels(chain, &accelerations, contact, &mut out);
        out.0
    }

    /// Accelerations of every mass point in the vehicle frame, J·q̈ + J̇·q̇, grouped like the
    /// forces: a_p = h_p + Σ_{k<ℓ} θ̈_k·L_k·n_k + θ̈_ℓ·∂p/∂θ_ℓ.
    fn point_accelerations(&mut self, chain: &Chain, velocity_product: &[V2]) -> Vec<V2> {
        let n = chain.q.len();
        let mut turning = Vec::with_capacity(n);
        let mut acc = self.origin();
        for k in 0..n {
            turning.push(acc);
            let la = self.g.mul(chain.lengths[k], chain.qdd[k]);
            let step = self.scale2(la, chain.normal[k]);
            acc = self.add2(acc, step);
        }
        chain
            .points
            .iter()
            .enumerate()
            .map(|(p, point)| {
                let l = point.link;
                let own = self.scale2(chain.qdd[l], chain.point_jacobians[p][l]);
                let a = self.add2(velocity_product[p], turning[l]);
                self.add2(a, own)
            })
            .collect()
    }

    /// The moment, force, shear and axial force at each pivot.
    fn pivot_load_channels(
        &mut self,
        chain: &Chain,
        accelerations: &[V2],
        tau: &[Id],
        contact: Option<Contact>,
        out: &mut Channels,
    ) {
        let model = self.model;
        for (j, pivot) in model.pivots.iter().enumerate() {
            let moment = self.g.neg(tau[j]);
            out.push(
                format!("moment_{}", pivot.name),
                ChannelKind::Moment,
                moment,
            );
        }
        let pivot_forces = self.pivot_forces(chain, accelerations, contact);
        for (j, pivot) in model.pivots.iter().enumerate() {
            out.push(
                format!("force_{}_x", pivot.name),
                ChannelKind::Force,
                pivot_forces[j].x,
            );
            out.push(
                format!("force_{}_y", pivot.name),
                ChannelKind::Force,
                pivot_forces[j].y,
            );
        }
        for (j, pivot) in model.pivots.iter().enumerate() {
            let shear = self.dot2(pivot_forces[j], chain.normal[j]);
            out.push(format!("shear_{}", pivot.name), ChannelKind::Force, shear);
            let along = self.dot2(pivot_forces[j], chain.e[j]);
            let axial = self.g.neg(along);
            out.push(format!("axial_{}", pivot.name), ChannelKind::Force, axial);
        }
    }

    /// Newton for everything above pivot j: F_j = Σ m·(a + a_v·x̂) + m·g·ŷ − F_HR·x̂ − Σ F_muscle,
    /// the muscles' tensions where their paths are fixed above the pivot, summed
    /// from the top link down so that each pivot adds its link's points to the one above.
    fn pivot_forces(
        &mut self,
        chain: &Chain,
        accelerations: &[V2],
        contact: Option<Contact>,
    ) -> Vec<V2> {
        let n = chain.q.len();
        let gravity = self.p("gravity");
        let mut pivot_forces = vec![self.origin(); n];
        let mut above = self.origin();
        for j in (0..n).rev() {
            for p in chain.on_link(j) {
                let a = accelerations[p];
                let ax = self.g.add(a.x, chain.pulse);
                let mut ay = self.g.add(a.y, gravity);
                if let Some(base_y) = chain.base_y {
                    ay = self.g.add(ay, base_y);
                }
                let mass = chain.points[p].mass;
                let inertial = V2 {
                    x: self.g.mul(mass, ax),
                    y: self.g.mul(mass, ay),
                };
                above = self.add2(above, inertial);
            }
            if let Some(contact) = contact
                && self.model.bodies[contact.body].link == j
            {
                above.x = self.g.sub(above.x, contact.force);
            }
            for k in 0..self.applied.len() {
                let (link, force) = self.applied[k];
                if link == j {
                    above.x = self.g.sub(above.x, force.x);
                    above.y = self.g.sub(above.y, force.y);
                }
            }
            pivot_forces[j] = above;
        }
        pivot_forces
    }

    /// The head CG in the vehicle frame and relative to T1, the rise of T1 and the head's
    /// rotation relative to T1.
    fn head_and_t1_channels(&mut self, chain: &Chain, out: &mut Channels) {
        let model = self.model;
        let t1 = chain.tips[0];
        if let Some(h) = model.head() {
            let p = chain.points[model.links.len() + h].position;
            out.push("head_cg_x", ChannelKind::Length, p.x);
            out.push("head_cg_y", ChannelKind::Length, p.y);
            // Relative to the top of the first link (T1), in that link's frame.
            let rel = V2 {
                x: self.g.sub(p.x, t1.x),
                y: self.g.sub(p.y, t1.y),
            };
            let x = self.dot2(rel, chain.normal[0]);
            let y = self.dot2(rel, chain.e[0]);
            out.push("head_cg_in_t1_x", ChannelKind::Length, x);
            out.push("head_cg_in_t1_y", ChannelKind::Length, y);
        }
        let t1_y0 = self.g.substitute(t1.y, &chain.at_initial);
        let rise = self.g.sub(t1.y, t1_y0);
        out.push("t1_rise", ChannelKind::Length, rise);
        if let Some(h) = model.head() {
            let link = model.bodies[h].link;
            let now = self.g.sub(chain.q[link], chain.q[0]);
            let then = self.g.sub(chain.initial[link], chain.initial[0]);
            let rotation = self.g.sub(now, then);
            let deg = self.deg(rotation);
            out.push("head_to_t1_rotation", ChannelKind::Angle, deg);
        }
        self.human_data_channels(chain, out);
    }

    /// The channels volunteer tests are compared on: rotations from the start, the head CG's
    /// displacement from its start, and the head's acceleration at its measuring point.
    /// Displacements and accelerations have x forward and z down (SAE J211), as a T1 motion is
    /// given; gravity is not in the accelerations.
    fn human_data_channels(&mut self, chain: &Chain, out: &mut Channels) {
        let model = self.model;
        let t1 = chain.tips[0];
        let t1_turn = self.g.sub(chain.q[0], chain.initial[0]);
        let deg = self.deg(t1_turn);
        out.push("t1_rotation", ChannelKind::Angle, deg);
        let Some(h) = model.head() else {
            return;
        };
        let body = &model.bodies[h];
        let link = body.link;
        let turn = self.g.sub(chain.q[link], chain.initial[link]);
        let deg = self.deg(turn);
        out.push("head_rotation", ChannelKind::Angle, deg);
        let cg = chain.points[model.links.len() + h].position;
        let (dx, dz) = self.displacement_down(cg, chain);
        out.push("head_cg_dx", ChannelKind::Length, dx);
        out.push("head_cg_dz", ChannelKind::Length, dz);
        let from_t1 = V2 {
            x: self.g.sub(cg.x, t1.x),
            y: self.g.sub(cg.y, t1.y),
        };
        let (dx, dz) = self.displacement_down(from_t1, chain);
        out.push("head_cg_dx_t1", ChannelKind::Length, dx);
        out.push("head_cg_dz_t1", ChannelKind::Length, dz);
        // The head's own axes: the vehicle's at t = 0, turned with the head by `turn`
        // (flexion turns forward towards down): x_h = (cos, −sin), z_h = (−sin, −cos).
        let (s, c) = (self.g.sin(turn), self.g.cos(turn));
        let minus_s = self.g.neg(s);
        let minus_c = self.g.neg(c);
        let x_head = V2 { x: c, y: minus_s };
        let z_head = V2 {
            x: minus_s,
            y: minus_c,
        };
        let along_x = self.p(&format!("bodies.{}.measuring_point.x", body.name));
        let along_z = self.p(&format!("bodies.{}.measuring_point.z", body.name));
        let ox = self.scale2(along_x, x_head);
        let oz = self.scale2(along_z, z_head);
        let offset = self.add2(ox, oz);
        let point = self.add2(cg, offset);
        let relative = self.acceleration_of(point, chain);
        let base = self.base_acceleration(chain);
        let a = self.add2(relative, base);
        let ax = self.dot2(a, x_head);
        let az = self.dot2(a, z_head);
        out.push("head_acc_x", ChannelKind::Acceleration, ax);
        out.push("head_acc_z", ChannelKind::Acceleration, az);
        let down = self.g.neg(a.y);
        out.push("head_acc_ground_x", ChannelKind::Acceleration, a.x);
        out.push("head_acc_ground_z", ChannelKind::Acceleration, down);
    }

    /// `v(t) − v(0)` of a vector of the coordinates, as (x forward, z down).
    fn displacement_down(&mut self, v: V2, chain: &Chain) -> (Id, Id) {
        let x0 = self.g.substitute(v.x, &chain.at_initial);
        let y0 = self.g.substitute(v.y, &chain.at_initial);
        let dx = self.g.sub(v.x, x0);
        let rise = self.g.sub(v.y, y0);
        (dx, self.g.neg(rise))
    }

    /// d²p/dt² of a point of the chain relative to the vehicle: J̇·q̇ + J·q̈.
    fn acceleration_of(&mut self, p: V2, chain: &Chain) -> V2 {
        let velocity = self.rate2(p, chain);
        let mut a = self.rate2(velocity, chain);
        for (&qdd, jac) in chain.qdd.iter().zip(self.jacobian2(p, &chain.q)) {
            let step = self.scale2(qdd, jac);
            a = self.add2(a, step);
        }
        a
    }

    /// The acceleration of the chain's base (the vehicle) relative to the ground: a_v along x,
    /// and in a run driven at T1 the root pivot's vertical acceleration along y.
    fn base_acceleration(&mut self, chain: &Chain) -> V2 {
        V2 {
            x: chain.pulse,
            y: chain.base_y.unwrap_or_else(|| self.g.zero()),
        }
    }

    /// Auxiliary channels: T1 and head CG horizontal kinematics for the criteria, and the top
    /// of every link for the figures and the report.
    fn auxiliary_channels(
        &mut self,
        chain: &Chain,
        accelerations: &[V2],
        contact: Option<Contact>,
        out: &mut Channels,
    ) {
        let model = self.model;
        let t1_velocity = self.rate2(chain.tips[0], chain);
        let t1_bias = self.rate2(t1_velocity, chain);
        let t1_jac = self.jacobian2(chain.tips[0], &chain.q);
        let mut t1_ax = t1_bias.x;
        for (&qdd, jac) in chain.qdd.iter().zip(&t1_jac) {
            let step = self.g.mul(qdd, jac.x);
            t1_ax = self.g.add(t1_ax, step);
        }
        out.auxiliary("t1_vx", ChannelKind::Velocity, t1_velocity.x);
        out.auxiliary("t1_ax", ChannelKind::Acceleration, t1_ax);
        if let Some(h) = model.head() {
            let point = model.links.len() + h;
            let v = self.rate2(chain.points[point].position, chain);
            out.auxiliary("head_cg_vx", ChannelKind::Velocity, v.x);
            out.auxiliary(
                "head_cg_ax",
                ChannelKind::Acceleration,
                accelerations[point].x,
            );
        }
        if let Some(contact) = contact {
            out.auxiliary("hr_penetration", ChannelKind::Length, contact.penetration);
        }
        // The chain's posture, for the figures and the report: they draw these positions
        // rather than repeat the kinematics.
        for (link, tip) in model.links.iter().zip(&chain.tips) {
            out.auxiliary(format!("top_{}_x", link.name), ChannelKind::Length, tip.x);
            out.auxiliary(format!("top_{}_y", link.name), ChannelKind::Length, tip.y);
        }
    }
}
