# MuJoCo simulator core, its tools and tests (see issue 3).
