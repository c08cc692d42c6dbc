//! Which implementation each [`Code`] is: the one place the selector is matched to its
//! [`SimCode`], above every implementation (so that none of them imports it back).

use super::code::{Capabilities, Code, SimCode};

impl Code {
    /// The implementation of this code.
    pub fn sim(self) -> &'static dyn SimCode {
        match self {
            Code::Native => &super::native::Native,
            Code::Liggghts => &super::external::Liggghts,
            Code::Yade => &super::external::Yade,
        }
    }

    /// What this code is and can do ([`SimCode::capabilities`]).
    pub fn capabilities(self) -> Capabilities {
        self.sim().capabilities()
    }
}
