//! Vehicle models: Medusa AUV 3-DOF dynamics with velocity tracker, and drones
