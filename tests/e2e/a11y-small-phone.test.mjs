// (issue 23, points 4 and 5) a11y-phone.test.mjs's checks of every screen at 360×640.
import { phoneA11yTest } from "./lib.mjs";

phoneA11yTest({ width: 360, height: 640 });
