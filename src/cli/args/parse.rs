//! Parsers of flag values that clap calls: finite numbers, pairs and vectors.

/// A finite number (NaN and ±Inf are refused with the flag's value named).
pub fn finite_f32(text: &str) -> Result<f32, String> {
    match text.trim().parse::<f32>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(format!("'{text}' is not a finite number")),
        Err(_) => Err(format!("'{text}' is not a number")),
    }
}

/// A finite number, in f64.
pub fn finite_f64(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(format!("'{text}' is not a finite number")),
        Err(_) => Err(format!("'{text}' is not a number")),
    }
}

/// Three finite numbers, X,Y,Z.
pub fn finite_vec3(text: &str) -> Result<glam::Vec3, String> {
    let parts: Vec<&str> = text.split(',').collect();
    match parts.as_slice() {
        [x, y, z] => Ok(glam::Vec3::new(
            finite_f32(x)?,
            finite_f32(y)?,
            finite_f32(z)?,
        )),
        _ => Err(format!("'{text}' is not X,Y,Z")),
    }
}

/// Two finite numbers, A,B.
pub fn finite_pair(text: &str) -> Result<(f32, f32), String> {
    match text.split_once(',') {
        Some((a, b)) => Ok((finite_f32(a)?, finite_f32(b)?)),
        None => Err(format!("'{text}' is not A,B")),
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Switch {
    On,
    Off,
}
