//! Runs over many scenes, above the pipeline: [`stress`] draws hard random scenes and checks
//! every answer's certificate, [`strategies`] are proptest strategies for scenes, and [`fuzz`]
//! runs property campaigns over them (the last two with the `proptest` feature).

#[cfg(feature = "proptest")]
pub mod fuzz;
#[cfg(feature = "proptest")]
pub mod strategies;
pub mod stress;
