//! What happens where the tip meets the glass: the impact law of a landing (Routh's process with
//! energetic restitution) and whether contact and flight exclude each other (the normal inverse
//! mass D, Painlevé's case). Functions of the model's state; uses `model` and `numeric`.

pub mod compliance;
pub mod compliant;
pub mod impact;
pub mod limit;
