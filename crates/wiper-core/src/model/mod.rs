//! What is solved: the parameters (Table 1 and beyond), the blade's constants and drive, the
//! friction law, the discrete state, the equations of motion on the glass (Eqs. 2-51) and in
//! free flight, and the initial equilibrium. Pure functions of a state; uses `numeric` and the
//! crate's errors, nothing that steps, detects or records.

pub mod blade;
pub mod equilibrium;
pub mod flight;
pub mod friction;
pub mod glass;
pub mod inputs;
pub mod lip;
pub mod mode;
pub mod params;
pub mod profile;
