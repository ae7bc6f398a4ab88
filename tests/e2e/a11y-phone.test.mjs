// (issue 23, points 4 and 5) A whole run at 390×844 (touch, a phone's user agent): on every distinct screen axe-core
// finds nothing (WCAG 2.0/2.1 A and AA and the best practices), there is one h1, the keyboard focus ring has at
// least 3:1 contrast (the first controls), and every tap target is at least 44 × 44 px (lib.mjs smallTargets:
// buttons, fields, sliders, the labels of radio buttons). 360×640: a11y-small-phone.test.mjs.
import { phoneA11yTest } from "./lib.mjs";

phoneA11yTest({ width: 390, height: 844 });
