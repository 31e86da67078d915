//! What is flown: missions of Table 1 as segments, their trajectories (Eq. 27, Eqs. 34-35), and
//! the step loop that flies an aircraft along them. Rotor and wing methods live in `physics`.

pub mod attitude;
pub mod endurance;
pub mod evaluate;
pub mod fly;
pub mod oei;
pub mod pack;
pub mod payload_range;
pub mod pitch;
pub mod plan;
pub mod quadrature;
pub mod sizing;
pub mod stand;
pub mod takeoff;
pub mod tilt;
pub mod trajectory;
pub mod volume;
pub mod wat;
