duration_s: 1
physics: {gravity_mps2: 1e300}
disturbance: {push_start_s: 0, push_duration_s: 0.5, push_force_N: [1e300, 0]}
plant: {payload_mass_kg: 1, payload_position_m: [1e300, 0, 0]}
