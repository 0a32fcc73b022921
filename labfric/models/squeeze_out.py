"""Squeeze-out, rupture and dewetting of a lubricant film in the asperity contacts of a sliding
rubber block: the predicted dry-patch fraction alpha(v) of the real contact area.

Nothing here is calibrated on a wet friction run. The inputs are the hysteresis solution of the
substrate and compound (its contact patches: width and local pressure, per solved speed), the
liquid (viscosity, molecular size, speed of sound), the spreading coefficient S of rubber,
substrate and liquid, and the rubber's storage modulus E'.

Physics, per contact patch j of the hysteresis solution (width w_j = 2 a_j, mean pressure p_j):

1. Squeeze film (Reynolds, rigid flat contact, isoviscous Newtonian liquid, no slip). For a disc
   of radius a under a mean pressure p, the film thins as

       dh/dt = -2 p h^3 / (3 eta a^2)   ->   h(t) = h0 / sqrt(1 + 4 h0^2 p t / (3 eta a^2))

   (e.g. Hamrock, Schmid & Jacobson, Fundamentals of Fluid Film Lubrication, ch. 15; the
   "Stefan-Reynolds" squeeze film). For a strip of half-width a (plane strain) the parabolic
   pressure p(x) = 6 eta (-dh/dt) (a^2 - x^2) / h^3 has the mean 4 eta (-dh/dt) a^2 / h^3 (the load
   per length eta (2a)^3 (-dh/dt) / h^3 of parallel plates), so the factor 4/3 is 1/2.
   In general h^-2 = h0^-2 + 2 p t / (k eta a^2), k = 3/2 (disc) or 4 (strip). The time to drain
   from h0 to h1 is t = k eta a^2 / (2 p) (h1^-2 - h0^-2). With the default h0 = infinity (a
   flooded inlet) the drain time does not depend on the start film (h0 >> h1).
   The contact patch is taken as rigid and flat: this is Lorenz & Persson's picture (Eur. Phys.
   J. E 32 (2010) 281) reduced to one contact size per patch; their result that the large-scale
   drainage is fast and the last nanometres are slow is what the h^-2 law gives.

2. Rupture. The film's interface potential after de Gennes (Rev. Mod. Phys. 57 (1985) 827),
   P(h) = S (a_m / h)^2 for h > a_m (P(a_m) = S, van der Waals decay), gives the disjoining pressure
   Pi(h) = -dP/dh = 2 S a_m^2 / h^3. For S < 0 it pulls the two solids together; the film ruptures
   when that suction exceeds the squeezing pressure that drains it:

       h_r = (2 |S| a_m^2 / p)^(1/3)                                           (S < 0)

   For S >= 0 the disjoining pressure is repulsive and holds the film at (2 S a_m^2 / p)^(1/3):
   the film never ruptures, no dry patch, alpha = 0 (Brochard-Wyart & de Gennes, J. Phys.:
   Condens. Matter 6 (1994) A9: only S < 0 films between rubber and solid are metastable).
   a_m = (M / (rho N_A))^(1/3) is the liquid's molecular size. h_r below a_m is outside the
   model (a film thinner than a molecule): h_r is held at a_m and the step warns.
   A surfactant solution (soap) adsorbs layers on both solids whose steric / electrostatic
   repulsion holds a squeezed film at its Newton black film thickness h_s (about 4 nm for ionic
   surfactants, a property of the liquid: ``stable_film_m``). Where h_r < h_s the film stops
   thinning at h_s, where the suction 2|S| a_m^2 / h_s^3 is weaker than the squeezing pressure:
   it does not rupture, that patch stays wet. (Pure liquids: h_s = 0.)

3. Dewetting. After rupture a dry patch grows from the patch centre with its rim at the
   dewetting speed of the film it opens (thesis Eq. 113, Brochard-Wyart & de Gennes 1994):

       v_d = S^2 / (h_r eta E')

   E' at the excitation frequency f = v / (2 w_j). Its dry radius is r(t) = v_d (t - t_s), the
   dry share of the patch min(1, (r / a)^2). v_d above the liquid's speed of sound is outside the
   model (the rim cannot outrun the liquid's pressure waves): it warns.

4. Contact time. The rubber slides through patch j in t_c = w_j / v (L_c = the patch width). A
   rubber element spends uniformly distributed times 0..t_c in the patch, so the patch's dry
   share is the mean of the dry share over residence times 0..t_c. With t_g = a / v_d the time
   for a rim to cross the patch and u = t_c - t_s:

       f = 0                              u <= 0   (the film has not ruptured yet)
       f = u^3 / (3 t_g^2 t_c)            0 < u <= t_g
       f = (u - 2 t_g / 3) / t_c          u > t_g

   f -> 1 as t_c -> inf (every patch whose film ruptures dries: the drained fraction is the
   area share of the patches that rupture), f -> 0 as t_c -> 0.

5. Two length scales (when the substrate has a finer scale than the one the hysteresis solution
   resolved: ``MicroScale``, a sine of wavelength lambda_m and amplitude A_m, e.g. the thesis'
   multi-indenter micro wave 20 um / 8 um that the dry solution leaves out). The macro patch only
   drains the bulk water, down to the micro peak-to-valley height 2 A_m where the micro asperity
   tips touch the rubber: t_1 = k eta a_j^2 / (2 p_j) (2 A_m)^-2. Then the micro asperities carry
   the patch's pressure p_j on the Westergaard contact of a sinusoid (Johnson, Contact Mechanics,
   1985, section 13.2): p_j = p* sin^2(pi b / lambda_m), p* = pi E* A_m / lambda_m, E* = E' /
   (1 - nu^2) at f = v / lambda_m, so a micro contact share phi = 2 b / lambda_m of the patch at
   pressure p_j / phi, of half-width b. Each micro contact breaks its thin film: t_2 = k eta b^2 /
   (2 (p_j/phi) h_r^2), h_r at p_j / phi, k = 4 (Westergaard's contacts are strips along the
   wave's crests: the film leaves sideways, plane flow); t_s = t_1 + t_2; the dry patch grows over b at v_d. The
   dry share of the patch's real contact is f (point 4 with t_s and t_g = b / v_d), its dry area
   phi f w_j; the rest of the patch holds the liquid in the micro valleys, as it holds air in the
   dry run (point 6: phi is not part of alpha). p_j >= p* is full micro contact (phi = 1).
   The micro scale is taken as the same everywhere in the patch and frictionless.

5b. A measured, self-affine substrate (``SelfAffineBand``; granite). The profile is sampled at dx,
   so the hysteresis solution knows nothing of the texture inside its contact patches below the
   Nyquist wavelength 2 dx. Its spectrum is extended there by the self-affine law it follows in the
   measured band (Persson's / Klueppel-Heinrich's picture, physics.md section 5 and 7):
   C1D(q) = B q^-(1+2H), H and B from the ``roughness`` result's fitted band, from 2 dx down to a
   cut-off lambda_1 (default the profilometer's lateral resolution, 0.5 um: nothing measured says
   what lies below it). The band's slope and height variances are (1/pi) int q^2 C1D dq and
   (1/pi) int C1D dq. Inside a patch at pressure p_j the rubber touches a share
   P = erf(sqrt(2) p_j / (E* s)) of it (Persson, J. Chem. Phys. 115 (2001) 3840:
   P = erf(1 / (2 sqrt(G))), G = <sigma^2> / (2 p^2), <sigma^2> the stress variance of full
   contact, here (E*/2)^2 s^2 with s the band's rms slope). The band is taken in the plane strain
   of the line scan, like the hysteresis solution whose patch pressures p_j it refines: a 3-D
   isotropic band (m2 = 2 s^2, P = erf(p / (E* s))) belongs with 3-D macro contacts, whose mean
   pressures are higher by about the same sqrt(2) (Persson's macro area of a surface against a
   profile), so the two consistent pictures give the same P and mixing them would not. At light
   load P = sqrt(8/pi) p / (E* s). E* is the rms of E'(q v / 2 pi) /
   (1 - nu^2) over the band weighted by each wavenumber's share of the slope variance (Persson's
   G sums q^3 C(q) |E(q v)|^2). The micro contacts are those of the finest wave, strips of
   half-width b = P lambda_1 / 2 (as 2 b / lambda for a sine); the macro patch drains down to
   2 sqrt(2) z_rms of the band (a sine's 2 A). Then point 5 with phi = P.
   The cut-off matters and is an assumption, not a measurement: at light load P ~ 1 / (E* s), s^2
   grows as lambda_1^-(2 - 2H) and E* with the finest scale's frequency v / lambda_1 (on the demo's
   granite, H = 0.86: P at 0.1 mm/s is 0.32 with lambda_1 = 0.5 um and 0.38 with 1 um, at 0.1 m/s
   0.09 and 0.14). The micro contacts are so small that they break their film at once: on such a
   band every micro contact is dry within t_c, alpha = 1 at every speed (point 6), and P(v) with its
   fall as E' stiffens is the dry run's contact as much as the wet run's.

5c. Micro contacts along the patch (with the patches' pressure profiles, ``PatchSet.profiles``;
   the dewetting step passes the hysteresis solution's field). Points 5 (its t_1 + t_2 against the
   patch's t_c) and 5c are the frame in which the micro crests travel with the rubber through the
   macro patch (``frame = rubber``: a rough rubber on a smooth substrate); the substrate's own
   texture is point 10's (the default). The macro patch's pressure is not
   uniform: Hertz-like (skewed by the rubber's loss), highest inside, zero at the edges, and the
   micro contacts follow it
   (Reynolds' squeeze film is local: each micro contact drains under its own load, a distribution
   of drain times over the patch instead of one). At each pressure sample x_i of patch j the finer
   scale takes the local p(x_i): phi_i, b_i, p_i / phi_i, h_r,i and t_s,i = t_1,j + t_2,i (the bulk
   drains over the whole patch under its mean pressure, t_1 of point 5). The rubber moves in +x
   through the steady field of the substrate's frame (the hysteresis solvers' convention), so the
   rubber at x_i entered the patch tau_i = (x_i - x_j,start) / v ago: its micro contact is dry where
   tau_i > t_s,i, its dry patch (v_d (tau_i - t_s,i) / b_i)^2 of it (the growth law of point 3).
   For a uniform pressure this is point 4's residence average (the samples' tau_i are uniform over
   0..t_c); with the real field the high-pressure middle, whose micro contacts are the widest and
   drain the slowest (t_2 ~ p^(5/6) at light load), is reached half-way through t_c, and the
   leading edge's rubber has had no time: the fall with speed comes from the distribution of drain
   times over the patch, not one. Without profiles, or with one scale, the patch mean is used.

6. The dry share f(v) = sum_j w_j phi_j f_j / sum_j w_j phi_j OF THE REAL CONTACT AREA (alpha with a
   work ratio of 1, point 8), the
   same area whose adhesion mu_adh,dry measures. Thesis Eq. 114 defines alpha = mu_adh,wet /
   mu_adh,dry, mu_adh,dry = tau_s A_c(v) / sigma0 with A_c the hysteresis solution's patches and
   tau_s fitted to the dry run (``labfric.models.adhesion``). The dry run touches the micro texture
   on the same share phi_j of each patch (elastic contact: adhesion cannot flatten it; on the
   multi-indenter's 20 um / 8 um wave the elastic energy to flatten it, pi E* A^2 / (4 lambda) =
   10 J/m^2 at E* = 16.5 MPa, about 100 times a dry work of adhesion of order 0.1 J/m^2), so the dry
   fit's tau_s A_c already carries sum_j w_j phi_j and its fall with speed (E' stiffening at the
   micro scale's frequency): tau_s = tau_true sum w phi / sum w. The wet run's dry contact is
   sum w phi f, and alpha = tau_true sum w phi f / (tau_true sum w phi) = the phi-weighted mean of
   f. Dividing by sum w instead (the patches' whole area) would count the micro contact share and
   its stiffening twice, once in the dry fit and once in alpha (``dry_share_of_patch_area`` in the
   output is that quotient, a diagnostic). Limits: t_c -> inf with every film rupturing gives
   alpha = 1 whatever phi (the drained fraction is the real-area share of the patches whose film
   ruptures), t_c -> 0 gives 0, S >= 0 gives 0. The patches
   are those the hysteresis step solved: on a measured profile (granite) the solution has many
   patches, small sharp ones at high pressure among large blunt ones, which is where the
   difference between substrates comes from. Between the solved speeds alpha is interpolated
   linearly in log v (each neighbour's patches evaluated at the target speed); outside them the
   nearest solved speed's patches are used and the step warns.

7. What the model does not reach (measured on the demo, ``labfric run sample_data/scene.toml --only
   prediction_mi prediction_granite --no-report``, dewetting v9-v12 with point 9's drainage, i.e.
   the micro crests travelling with the rubber, ``frame = rubber``; point 10 has the default's). Every film
   that ruptures does so within milliseconds: on the multi-indenter t_s = 0.5-5.3 ms over the patch
   (point 5c; 0.1 mm/s) .. 5 us-1.9 ms (0.1 m/s) against t_c = 2.3 s .. 1.8 ms, on granite
   t_s <= 14 us against t_c >= 0.12 ms, and v_d ~ 200 m/s crosses a micro contact in nanoseconds.
   Point 9's drainage through the texture is fast too where it is open: the multi-indenter's grooves
   drain to the block's sides in 2-30 ms (drained share 1.00 at 0.1 mm/s, 0.98 at 0.1 m/s); on granite
   the patches whose micro contact stays below percolation drain in ms-s, those above it seal pools
   (up to 45 of 256 patches; drained share 0.81 at 0.1 mm/s rising to 1.00 at 0.1 m/s, where the
   stiffer rubber touches less). So the dry share f (point 6 with point 9) is 1.00, 0.995, 0.87, 0.14
   on the multi-indenter at 0.1, 1, 10, 100 mm/s and 0.81, 0.85, 0.96, 1.00 on granite; with point
   8's work ratio (0.478) alpha is 0.479, 0.476, 0.416, 0.069 and 0.389, 0.407, 0.459, 0.478, against
   the synthetic truth's 0.35, 0.33, 0.25, 0.10 and 0.33, 0.31, 0.27, 0.20 (water RMS relative error
   of the friction 38.6 % / 58.0 %; 38.8 % / 66.8 % without point 9; 57 % / 67 % before the strip
   factor of point 1 was corrected from 2 to 4). Two gaps remain.
   The level. At long contact times alpha is the work ratio times (1 - the trapped share): 0.35 / 0.478
   = 0.73 of the real contact dry after seconds (0.65-0.71 on granite) needs ~30 % of it kept wet at
   every speed, or W_dry near 41.9 / 0.35 = 120 mN/m instead of 87.5 (point 8: gamma_F is the weak
   input; nothing here picks it). Persson et al. (Eur. Phys. J. E 35 (2012) 5) trap liquid only where
   the contact percolates (A/A0 >= 0.42, sealed pools). On the multi-indenter that cannot set a level
   over the decades whatever the micro texture's orientation: along the patch (point 5c) the micro
   contact share reaches 0.44 at 0.1 mm/s (half the real contact above 0.42), 0.417 at 1 mm/s and 0.30
   at 0.1 m/s, so pools could seal (were the texture isotropic) only at the slowest speed; its grooves
   are open along the crests anyway. The micro contact share cannot bound the dry share either: it is
   part of the dry run's contact too (point 6), and a bound by it would count it twice. On granite the
   sealed pools hold 19 % of the dry contact wet at 0.1 mm/s. The thesis' H-CB80 observation (more dry
   patches than H-CB40 below 10 mm/s, from its lower real contact and higher local pressure) points the
   same way as the percolation (a stiffer rubber touches less, seals fewer pools, dries more), and
   against "every contact dries at long times" (which gives the same dry share for every compound): a
   trapped share on the multi-indenter that the stated topography does not give.
   The fall with speed: the truth's alpha at 0.1 m/s is 0.29 (multi-indenter) and 0.6 (granite) of its
   0.1 mm/s value, the model's 0.14 and 1.23. On the multi-indenter the rupture times of point 5c give
   a fall that is too steep and too late (it starts above 10 mm/s). Granite's rise is the drainage
   alone (its dry share equals its drained share at every speed: every micro contact ruptures in
   ns-us), and within the drainage it is the percolation: the real contact in patches whose texture
   seals pools (column ``sealed_share``) is 0.25, 0.14, 0.013, 0 at 0.1, 1, 10, 100 mm/s, and the open
   patches near the threshold drain slowly (their drained share 0.89 at 0.1 mm/s, 1.00 at 0.1 m/s).
   What moves it is the band's E*, 12.5, 16.6, 31.5, 86.4 MPa at those speeds (the rubber stiffening at
   the band's frequencies q v / 2 pi): the same patches at each speed with E* held at its 0.1 m/s value
   drain to 1.00 at every speed, held at its 0.1 mm/s value to 0.81, 0.72, 0.59, 0.44, falling (the
   shorter time under the block, point 9; ``labfric bench prediction`` prints both in its notes). So
   contact time against drain time alone would fall; the stiffening (softer rubber at low speed touches
   more, crosses the percolation threshold) turns it into a rise. That is the contact mechanics the dry
   run has too, not an artefact of the patch mean: deciding the percolation per pressure sample instead
   of per patch seals more at low speed (half the real contact at 0.1 mm/s, 0.37 at 1 mm/s, 0.09 at 10
   mm/s), alpha about 0.35, 0.37, 0.43, 0.47, a steeper rise (water RMS about 52 %, not built: the
   per-patch mean-field drainage would be applied to pressure samples it does not describe). The
   sliding rubber's Couette flux through the open band does not shorten the drain time in Lorenz &
   Persson's mean field (it enters and leaves a patch alike, u(t) is the patch's), so the time stays
   the texture's under the block. A fall spread over three decades needs drain times spread from ms to
   about 0.1 s on most of the contact, which neither Reynolds' film of the micro contacts nor Lorenz &
   Persson's drainage through the texture gives on these inputs. Candidates not built, each needing
   more than the inputs give: liquid sealed by the contact's own closing edge (the adhesive S < 0 case:
   the dimple of Roberts & Tabor, Proc. R. Soc. A 325 (1971) 323, puddles trapped when the rim dewets
   first, evacuation orders of magnitude slower than for S > 0), whose trapped share needs the approach
   history and the rubber's nano roughness; the rubber's own roughness (its filler texture, not
   measured) as the channels of the multi-indenter's micro contacts; dry contact enlarged by adhesion
   at the finest scales (the energy to flatten the granite band's finest decade, 5-0.5 um, is about
   0.24 J/m^2, of the order of a dry work of adhesion, so the dry run may touch more than P there, the
   wet run, with W_wet, less; on the multi-indenter's wave it is 10 J/m^2, no); adsorbed water in the
   dry patches lowering tau_s (a wet shear strength, not measured). Earlier versions (dewetting v5)
   divided the dry area by the patches' whole area and matched the truth's level (0.395 / 0.322 at 0.1
   mm/s) through the micro contact share, counted twice.

8. Work of separation in the liquid (``Liquid.work_ratio``). Eq. 40's shear strength has the form
   of a bond / viscoelastic-crack picture of adhesive friction: the energy is dissipated where the
   interface opens at the trailing edge of each contact (Chernyak & Leonov, Wear 108 (1986) 105;
   Schallamach, Wear 6 (1963) 375), tau_s0 (1 + r g(v)) as Persson's crack G(v) = W (1 + f(v a_T)),
   so tau_s0 is proportional to the work of separation W. In air the opening makes the rubber and
   the substrate surfaces, W_dry = gamma_R + gamma_F - gamma_RF (Dupre); under the liquid the gap
   fills with liquid at once and makes the rubber-liquid and substrate-liquid interfaces,
   W_wet = gamma_RL + gamma_FL - gamma_RF = -S (Israelachvili, Intermolecular and Surface Forces,
   3rd ed., 2011, ch. 17). A dry patch under the liquid therefore carries the adhesive friction
   of the dry run times W_wet / W_dry, and

       alpha = (W_wet / W_dry) f                     (f: the dry share of the real contact, point 6)

   S >= 0 gives W_wet <= 0 (the liquid separates the solids by itself) and alpha = 0 whatever f;
   a ratio of 1 is points 1-7 alone. W_dry comes from the ``spreading`` step (the rubber's and the
   substrate's total surface energies and gamma_RF); without it the ratio is 1 and the step warns
   (alpha is then the dry share alone, an upper bound). A ratio above 1 (two hydrophobic solids
   attract more strongly under water than in air) is kept, not clipped.
   The premise is contested: Tiwari, Tolpekina, van Benthem, Gunnewiek & Persson, Front. Mech.
   Eng. 6 (2021) 620233, find the pull-off in a fluid strongly reduced with W but the sliding
   friction of a dry real contact nearly unaffected (stick-slip of nano regions inside the
   contact, not the opening at its edge). With the demo's energies (the sample scene: Table 15 and
   the aluminium's gamma_F = 62.9 mN/m derived in it) the ratio is 41.9 / 87.5 = 0.478.
   gamma_F is the weak input: the thesis gives no component of its aluminium, and Tables 15-16 do
   not fix it (``plugins/spreading.py``: a rotation about water keeps every printed energy while
   41.9 / W_dry runs from about 0.15 to 1.1). The scene's 62.9 solves Eq. 112 with Table 15's
   gamma_RF and gamma_FL and the rubber's OWRK fit, which by Eq. 112 would give gamma_RL = 30.6
   against Table 15's 12.4 (the thesis' rubber is more polar than the sample fit: any rubber with
   gamma_RL = 12.4 against water needs a polar part above 12.7 mN/m); with that fit throughout
   (S = -60.1) the ratio would be 0.69, with the other root of Eq. 112 (gamma_F = 10.3, water angle
   110 deg) 1.2. The granite's energies are not measured: the scene's granite steps take the
   aluminium's S and W.

9. Drainage of the texture under the block (``drainage``, ``labfric.models.squeeze_rough``; Lorenz &
   Persson, Eur. Phys. J. E 32 (2010) 281). Points 1-5c drain each contact's own film; the liquid in
   the substrate's texture around the micro contacts must also leave the nominal contact, through
   the texture's channels, before the real contact can reach its dry size: -du/dt = c u^3 phi_p(u)
   (p_j - p_c(u)) / (12 eta l^2) for the average separation u of the texture under patch j's
   pressure p_j, the solids carrying p_c(u), the liquid the rest. Only the drained share
   f_drain = A(p_c(t)) / A(p_j) of the dry contact can dry: f_j -> f_j f_drain,j. The texture is the
   substrate's and stays under the block for t = block_length / v, so f_drain,j is its mean over
   0..t. The way out is the shortest open path: the multi-indenter's micro wave (crests parallel to
   the macro ridges, the thesis' 2-D model) seals the grooves across the sliding direction with its
   contact lines, so they drain along the crests to the block's sides, l = block_width / 2; the
   granite's band is isotropic and open across each patch (l = a_j) unless its contact share
   reaches the percolation threshold 0.42, where the pools are sealed and keep their liquid. The
   isotropic band carries the 3-D macro pressure sqrt(2) p_j (point 5b's equivalence), so its dry
   contact erf(sqrt(2) p_j / (E* s)) is point 5b's micro contact share phi_j.
   Limits: t -> inf gives 1 (or the sealed share), t -> 0 gives 0. Without it (``drainage = none``)
   the texture is taken as drained at once (f_drain = 1). The dewetting step reads f_drain,j from
   the interface shape's dimensionless drain table (``labfric.models.squeeze_rough`` point 4: every
   patch, speed and liquid of a step in one lookup per liquid, within 1.3e-4 of the direct
   integration on the demo).

10. The frame of the micro contacts (issue 18, question 1; ``frame = substrate``, the default, and
   ``crest_dry_fraction``). The multi-indenter's 20 um micro wave and granite's band are the
   SUBSTRATE's: in steady sliding the macro patch and the micro crests inside it are fixed in the
   substrate frame and the rubber streams through them. Points 5 and 5c let each micro contact
   travel with the rubber, squeezing one film for the whole macro patch (w_j / v); in the substrate
   frame a rubber element crosses a crest of length 2 b, then a valley, then the next crest:
   - The film arriving. Point 9's drainage lowers the texture's liquid pressure, not its volume: the
     valleys stay full at the contact's mean gap (Westergaard A (1 - x + x ln x), micrometres; a
     band's Persson separation), at every position along the patch. So the rubber reaches every
     crest with micrometres of liquid (h_in = 2 A_m, 2 sqrt(2) z_rms: its h_in^-2 moves the rupture
     speed by (h_r / h_in)^2 ~ 1e-7), and the macro patch's bulk film is the macro inlet's
     hydrodynamic film (Hamrock-Dowson 0.05-3.6 nm on the demo, far below 2 A_m): point 5's t_1 is
     no part of it, and the position along the patch enters only through the local pressure.
   - The passage. Between the resting crest and the rubber sliding at v the liquid moves at their
     mean v / 2 (Couette): it crosses the crest in t_pass = 4 b / v, squeezed at the crest's local
     pressure p_i / phi_i (point 1, strip) to h = sqrt(eta v L / (4 p)), L = 2 b. Reynolds' steady
     solution for a rigid plane crest (the slider bearing, tested by a finite-difference solve) gives
     the same law, 0.40 sqrt(eta v L / p) at its best inclination: the passage film is 1.25 times
     it. The film reaches h_r within one passage below v_c = 2 p h_r^2 / (eta b).
   - The dry spot. Fixed on its crest, it persists while its dewetting front holds against the
     incoming rubber, v_d > v: then the crest stays dry (f = 1); for v_d <= v only each passage's
     transient dry patch counts (point 4's mean over 0..t_pass). Here v_d >= 55 m/s at h_r: every
     crest that ruptures stays dry, every other stays wet, alpha = (W_wet / W_dry) x the drained real
     contact of the crests with v < v_c (point 9's f_drain unchanged: the texture stays under the block
     for L_block / v).
   On the demo (pressure samples of each patch, 5/50/95 % of v_c): multi-indenter b = 4.2 um, v_c =
   3.4/3.5/4.9 mm/s at the 0.1 mm/s patch set, b = 2.8 um, 6.2/6.5/9.8 mm/s at the 0.1 m/s set; granite
   b = 0.07-0.02 um, v_c = 0.09/0.18/1.1 m/s .. 0.52/1.2/7.3 m/s. alpha at 0.1, 0.32, 1, 3.2, 10, 32,
   100 mm/s: multi-indenter 0.479, 0.479, 0.478, 0.478, 0, 0, 0 (the moving frame: 0.479, 0.479,
   0.476, 0.467, 0.416, 0.256, 0.069); granite unchanged, 0.389 .. 0.478 (every crest ruptures within
   its passage up to 0.1 m/s: its dry share is its drained share in both frames). Water RMS relative
   error of the friction 57.1 % / 57.9 % (moving frame 38.7 % / 57.9 %); water + soap 0.95 % / 0.87 %,
   soap 5.4 % / 5.5 % (S >= 0 or a held film: no crest ruptures in either frame).
   Which is right: (b), the fixed crest, for the substrate's texture; (a) is right only for a
   texture that moves with the rubber (its own roughness on a smooth substrate: ``frame = rubber``).
   The moving frame's gradual fall on the multi-indenter came from squeezing a micro contact for the
   patch's w / v (plus the bulk's t_1), 14-16 times its crest's 4 b / v: a kinematic error, not physics
   to keep. The fixed
   crest gives a switch, not the truth's fall over three decades: one sine has one crest size and
   nearly one pressure, so v_c spreads by a factor 1.4 only; a factor 2 in the film's prefactor
   moves v_c by 4 and leaves a switch; a spread of crest sizes (a real pin's texture, not described)
   would spread it. And the wet state above v_c is metastable: with v_d >> v a dry spot, once
   nucleated, dries its crest at any lab speed; a film above h_r that nucleates holes anyway
   (heterogeneous nucleation, not modelled) gives alpha = (W_wet / W_dry) x drained share at every
   speed (multi-indenter 0.479 -> 0.470, water RMS 100 %). Nucleation only at h_r (point 2) is the
   default. gamma_F (point 8) covers the whole level gap: the multi-indenter's 0.351 at 0.1 mm/s is
   W_wet / W_dry with W_dry = 119 mN/m, gamma_F = 94.7 mN/m, inside the rotation's admissible range
   (ratio 0.15-1.1). Water RMS (multi-indenter / granite) against gamma_F: the scene's root 62.9
   (ratio 0.479) 57.1 / 57.9 % (moving frame 38.7 / 57.9); the other root 10.3 (1.20) 179 / 260 %
   (210 / 260); the admissible ends 13.5 (1.10) 160 / 232 % (187 / 232) and 254.6 (0.15) 60.5 / 45.6 %
   (45.9 / 45.6); 94.7 (0.351) 48.7 / 26.8 % (13.4 / 26.8): no gamma_F brings the fixed crest's switch
   within 15 %, the moving frame meets it on the multi-indenter only with a gamma_F chosen from the wet
   run, which is not allowed.

11. Granite's rise (issue 18, question 2). Persson, Tartaglino, Albohr & Tosatti (Phys. Rev. B 71
   (2005) 035428; Nature Mater. 3 (2004) 882) find wet friction 20-30 % below dry at low speed from
   water sealed in the substrate's pools, which "smoothens the substrate": a loss of the hysteresis
   contribution of the roughness inside the pools. Point 9 takes the same percolation (Persson et al.
   2012: the real contact at the finest scale percolates at A/A0 = 0.42) but applies it to the dry
   share of the adhesion, and at a magnitude the finest scale sets: the real contact in sealing
   patches at 0.1 mm/s is 0.14, 0.25, 0.53 with the band cut at 0.25, 0.5 (default), 1 um, the drained
   share 0.87, 0.81, 0.74, granite's alpha at 0.1 mm/s 0.415, 0.389, 0.356 (water RMS 61.9, 57.9,
   51.0 %; micro_cutoff). No measurement fixes the cut-off, and a surface rough below it touches less
   at the finest scale and seals less. Its speed dependence runs the wrong way for the truth: sealed at
   low speed (the band's E* 12.5 MPa), open at 0.1 m/s (86 MPa). The thesis' sentence ("the micro
   texture favours through its sharpness the breakdown of the water at low speed due to higher local
   pressure"; "the macro texture is responsible of the water evacuation ... especially at higher
   speeds") asks for two things: the micro contacts' local pressure and size decide the breakdown,
   and it is speed-limited (easy at low speed); the macro texture's evacuation takes over at high
   speed. Point 10 gives the first its meaning (v_c ~ p^(1/3) / b: granite's crests, 50-150 times
   smaller than the multi-indenter's, break the film up to 0.1-1 m/s, the multi-indenter's up to
   5 mm/s: granite flatter), but on these inputs granite's breakdown is not speed-limited within
   0.1 mm/s-0.1 m/s, and the macro texture's drainage completes at every speed (drained share of the
   open patches -> 1): neither makes granite's alpha fall, and the sealing makes it rise.

Assumptions: isothermal, Newtonian, no cavitation or slip; the contact patch is flat and rigid
during drainage (no elastohydrodynamic dimple); the rubber's deformation (patch sizes and
pressures) is that of the dry hysteresis solution; the pressure is the patch mean for the bulk
drainage and for one-scale patches (point 5c resolves the micro contacts); one nucleus per
(micro) contact at its centre; no surfactant film stabilisation beyond what S says.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from labfric.errors import InputError

AVOGADRO = 6.02214076e23
#: the factor k of h^-2 = h0^-2 + 2 p t / (k eta a^2)
GEOMETRY_FACTOR = {"disc": 1.5, "strip": 4.0}

MODEL_NAME = ("squeeze-out + rupture + dewetting per contact patch of the hysteresis solution: "
              "t_s = k eta a^2 / (2 p h_r^2), h_r = (2|S| a_m^2/p)^(1/3), v_d = S^2/(h_r eta E'), t_c = w/v; "
              "alpha = (W_wet / W_dry) x dry share, W_wet = -S")
#: what the dewetting step adds to MODEL_NAME per frame of the finer scale's crests (point 10)
FRAME_NAME = {"substrate": "micro crests fixed in the substrate frame: the film crosses a crest in t_pass = 4 b / v, "
                           "dry if t_s < t_pass and v_d > v",
              "rubber": "micro crests travelling with the rubber through the macro patch: t_s = t_1 + t_2 "
                        "against the time since the patch's leading edge"}
MODEL_SOURCE = ("Reynolds squeeze film (rigid disc); Westergaard / Persson (J. Chem. Phys. 115 (2001) 3840) micro "
                "contacts; de Gennes, Rev. Mod. Phys. 57 (1985) 827 (disjoining "
                "pressure); Brochard-Wyart & de Gennes, J. Phys.: Condens. Matter 6 (1994) A9 (dewetting under "
                "rubber, thesis Eq. 113); Lorenz & Persson, Eur. Phys. J. E 32 (2010) 281 (squeeze-out); Chernyak & "
                "Leonov, Wear 108 (1986) 105 (adhesive friction ~ work of separation)")


def _factor(geometry: str) -> float:
    if geometry not in GEOMETRY_FACTOR:
        raise InputError(f"squeeze film geometry must be one of {', '.join(GEOMETRY_FACTOR)}, got {geometry!r}")
    return GEOMETRY_FACTOR[geometry]


def squeeze_film_thickness(h0, t, pressure, viscosity, radius, geometry: str = "disc"):
    """Film thickness h(t) (m) of a rigid flat contact of radius (disc) or half-width (strip)
    ``radius`` (m) squeezed at mean ``pressure`` (Pa) through a liquid of ``viscosity`` (Pa s)."""
    k = _factor(geometry)
    h0 = np.asarray(h0, float)
    return h0 / np.sqrt(1.0 + 2.0 * h0 ** 2 * np.asarray(pressure, float) * np.asarray(t, float)
                        / (k * viscosity * np.asarray(radius, float) ** 2))


def squeeze_time(h_end, pressure, viscosity, radius, h_start=math.inf, geometry: str = "disc"):
    """Time (s) to drain the film from ``h_start`` (default: flooded, infinite) to ``h_end`` (m);
    0 where the start film is already thinner."""
    k = _factor(geometry)
    h_end = np.asarray(h_end, float)
    h_start = np.asarray(h_start, float)
    inv_start = np.where(np.isfinite(h_start), 1.0 / np.where(np.isfinite(h_start), h_start, 1.0) ** 2, 0.0)
    t = k * viscosity * np.asarray(radius, float) ** 2 / (2.0 * np.asarray(pressure, float)) * (h_end ** -2.0 - inv_start)
    return np.maximum(t, 0.0)


def molecular_size(molar_mass_kg_mol: float, density_kg_m3: float) -> float:
    """a_m = (M / (rho N_A))^(1/3), the edge of the volume one molecule takes (m)."""
    return (molar_mass_kg_mol / (density_kg_m3 * AVOGADRO)) ** (1.0 / 3.0)


def rupture_thickness(spreading_N_m: float, pressure, molecule_m: float):
    """h_r = (2 |S| a_m^2 / p)^(1/3) for S < 0; NaN for S >= 0 (a stable film, see the docstring)."""
    pressure = np.asarray(pressure, float)
    if spreading_N_m >= 0.0:
        return np.full(pressure.shape, np.nan)
    return (2.0 * abs(spreading_N_m) * molecule_m ** 2 / pressure) ** (1.0 / 3.0)


def dewetting_speed(spreading_N_m: float, film_m, viscosity: float, storage_modulus):
    """v_d = S^2 / (h eta E') (thesis Eq. 113), m/s."""
    return spreading_N_m ** 2 / (np.asarray(film_m, float) * viscosity * np.asarray(storage_modulus, float))


def work_of_separation_ratio(spreading_N_m: float, dry_work_N_m: float) -> float:
    """W_wet / W_dry (docstring, point 8): W_wet = -S, the work to open the rubber-substrate contact
    under the liquid, over the dry work of adhesion W_dry = gamma_R + gamma_F - gamma_RF (any one
    unit for both); 0 for S >= 0 (the liquid opens the contact by itself)."""
    if not (math.isfinite(dry_work_N_m) and dry_work_N_m > 0.0):
        raise InputError(f"squeeze-out: the dry work of adhesion must be > 0 (got {dry_work_N_m!r}): the rubber and "
                         "the substrate would not adhere in air")
    if not math.isfinite(spreading_N_m):
        raise InputError(f"squeeze-out: the spreading coefficient is undetermined ({spreading_N_m!r})")
    return max(0.0, -spreading_N_m) / dry_work_N_m


def dry_radius(t, rupture_time, v_d):
    """Radius (m) of the dry patch at time t: nucleated at ``rupture_time``, its rim running at v_d."""
    return np.asarray(v_d, float) * np.maximum(np.asarray(t, float) - rupture_time, 0.0)


def patch_dry_fraction(contact_time, rupture_time, growth_time):
    """Residence-averaged dry share f of one patch (docstring, point 4): ``growth_time`` t_g = a / v_d."""
    tc = np.asarray(contact_time, float)
    ts = np.asarray(rupture_time, float)
    tg = np.asarray(growth_time, float)
    u = tc - ts
    with np.errstate(divide="ignore", invalid="ignore"):
        slow = u ** 3 / (3.0 * tg ** 2 * tc)
        fast = (u - 2.0 * tg / 3.0) / tc
    f = np.where(u <= 0.0, 0.0, np.where(u <= tg, slow, fast))
    return np.clip(np.nan_to_num(f, nan=0.0), 0.0, 1.0)


#: where the finer scale's crests are (``evaluate``'s frame; point 10)
FRAMES = ("substrate", "rubber")


def crest_passage_time(half_width, v):
    """Time (s) a film takes to cross a crest of length 2 b fixed in the substrate frame (point 10):
    the liquid between the resting crest and the rubber sliding at v moves at their mean, v / 2
    (Couette), so 2 b / (v / 2) = 4 b / v."""
    return 4.0 * np.asarray(half_width, float) / v


def crest_film_thickness(h_in, pressure, viscosity, half_width, v):
    """Film (m) leaving a rigid flat crest of half-width b fixed in the substrate frame under the
    rubber sliding at v (point 10): the strip squeeze film of point 1 over the passage time
    ``crest_passage_time``; from a flooded valley (h_in -> inf) sqrt(eta v L / (4 p)), L = 2 b."""
    h_in = np.asarray(h_in, float)
    inv_in = np.where(np.isfinite(h_in), 1.0 / np.where(np.isfinite(h_in), h_in, 1.0) ** 2, 0.0)
    k = GEOMETRY_FACTOR["strip"]
    squeeze = 2.0 * np.asarray(pressure, float) * crest_passage_time(half_width, v) / (
        k * viscosity * np.asarray(half_width, float) ** 2)
    return 1.0 / np.sqrt(inv_in + squeeze)  # h^-2 = h_in^-2 + 2 p t / (k eta b^2), point 1


def crest_dry_fraction(v, rupture_time, half_width, v_d):
    """Steady dry share of crests fixed in the substrate frame (point 10), the rubber sliding at v:
    0 where the film crossing a crest does not reach its rupture film (``rupture_time``, from the
    valley's film, is longer than the passage); 1 where it does and the dewetting front holds
    against the incoming rubber (v_d > v); else no dry spot persists and only the transient one
    of each passage counts (point 4's mean with t_c the passage time and t_g = b / v_d)."""
    t_pass = crest_passage_time(half_width, v)
    ts = np.asarray(rupture_time, float)
    v_d = np.asarray(v_d, float)
    with np.errstate(divide="ignore"):
        transient = patch_dry_fraction(t_pass, ts, np.asarray(half_width, float) / v_d)
    return np.where(ts < t_pass, np.where(v_d > v, 1.0, transient), 0.0)


def contact_patches(x_m, pressure_Pa, profiles: bool = False):
    """(widths m, mean pressures Pa) of the contiguous loaded stretches of one period of a
    periodic pressure field on an even grid ``x_m``; with ``profiles`` also each patch's pressure
    samples in +x order (a list of arrays; the rubber enters a patch at its smallest x)."""
    x = np.asarray(x_m, float)
    p = np.asarray(pressure_Pa, float)
    if x.size < 2 or p.shape != x.shape:
        raise InputError("squeeze-out: the contact pressure field needs x and p of the same length (>= 2)")
    dx = float(x[1] - x[0])
    on = p > 0.0
    if not on.any():
        return (np.zeros(0), np.zeros(0)) + (([],) if profiles else ())
    if on.all():
        return (np.array([dx * x.size]), np.array([float(p.mean())])) + (([p.copy()],) if profiles else ())
    shift = -int(np.argmin(on))  # start on an unloaded point: no patch is cut by the period's end
    on, p = np.roll(on, shift), np.roll(p, shift)
    edges = np.flatnonzero(np.diff(np.r_[0, on.astype(int), 0]))
    starts, ends = edges[::2], edges[1::2]
    widths = (ends - starts) * dx
    loads = np.add.reduceat(np.where(on, p, 0.0), starts) * dx  # each patch's samples (the gaps hold 0)
    if profiles:
        return widths, loads / widths, [p[a:b].copy() for a, b in zip(starts, ends)]
    return widths, loads / widths


@dataclass
class Liquid:
    """What the squeeze-out model needs of a lubricant."""

    name: str
    viscosity_Pa_s: float
    molecule_m: float
    sound_speed_m_s: float | None
    spreading_N_m: float
    stable_film_m: float = 0.0
    #: W_wet / W_dry, the adhesive friction of a dry patch under this liquid over the dry run's
    #: (docstring, point 8); 1 when the dry work of adhesion is unknown
    work_ratio: float = 1.0


@dataclass
class MicroScale:
    """A finer sinusoidal scale inside every contact patch (docstring, point 5)."""

    wavelength_m: float
    amplitude_m: float
    poisson: float = 0.5


def westergaard_contact(pressure, wavelength_m, amplitude_m, reduced_modulus):
    """Contact share phi = 2 b / lambda and half-width b (m) of a frictionless elastic contact on
    the sinusoid A cos(2 pi x / lambda) under mean ``pressure`` (Westergaard; Johnson 1985, 13.2):
    p = p* sin^2(pi b / lambda), p* = pi E* A / lambda; phi = 1 at p >= p*."""
    p_star = math.pi * np.asarray(reduced_modulus, float) * amplitude_m / wavelength_m
    ratio = np.clip(np.asarray(pressure, float) / p_star, 0.0, 1.0)
    phi = 2.0 / math.pi * np.arcsin(np.sqrt(ratio))
    return phi, 0.5 * phi * wavelength_m


@dataclass
class SelfAffineBand:
    """The self-affine roughness finer than the resolved topography inside every contact patch
    (docstring, point 5b): 1-D PSD C1D(q) = prefactor q^-(1 + 2H) (m^3, q in rad/m; the
    ``roughness`` step's convention z_rms^2 = (1/pi) int C1D dq) from ``lambda_long_m`` down to
    ``lambda_short_m``."""

    hurst: float
    prefactor: float
    lambda_long_m: float
    lambda_short_m: float
    poisson: float = 0.5

    def _q(self):
        return 2.0 * math.pi / self.lambda_long_m, 2.0 * math.pi / self.lambda_short_m

    def slope_variance(self) -> float:
        """<(dz/dx)^2> of the band's profile: (1/pi) int q^2 C1D dq."""
        qs, q1 = self._q()
        e = 2.0 - 2.0 * self.hurst
        return self.prefactor / (math.pi * e) * (q1 ** e - qs ** e)

    def height_variance(self) -> float:
        """<z^2> of the band's profile: (1/pi) int C1D dq."""
        qs, q1 = self._q()
        return self.prefactor / (2.0 * math.pi * self.hurst) * (qs ** (-2.0 * self.hurst) - q1 ** (-2.0 * self.hurst))

    def effective_modulus(self, v: float, modulus_of, n: int = 16) -> float:
        """E* = E'/(1 - nu^2) of the band at sliding speed v: the rms over its wavenumbers of
        E*(f = q v / 2 pi), each weighted by its share of the slope variance (q^(2 - 2H) per
        log q), as Persson's G(q) sums q^3 C(q) |E(q v)|^2 over the scales."""
        qs, q1 = self._q()
        q = np.geomspace(qs, q1, n)
        w = q ** (2.0 - 2.0 * self.hurst)
        E = np.asarray(modulus_of(q * v / (2.0 * math.pi)), float) / (1.0 - self.poisson ** 2)
        return float(np.sqrt((w * E ** 2).sum() / w.sum()))


def persson_contact(pressure, band: SelfAffineBand, reduced_modulus):
    """Contact share P and micro-contact half-width b (m) of an elastic half-space on the band
    under mean ``pressure``, in the plane strain of the line scan (docstring, point 5b): Persson's
    P = erf(1 / (2 sqrt(G))), G = <sigma^2> / (2 p^2) with <sigma^2> = (E*/2)^2 s^2 the stress
    variance of full contact on the profile (each mode q needs E* q z_q / 2), s its rms slope, i.e.
    P = erf(sqrt(2) p / (E* s)); light load: P = sqrt(8/pi) p / (E* s). b = P lambda_short / 2 (the
    contact share of the finest wave, like Westergaard's 2 b / lambda)."""
    s = math.sqrt(band.slope_variance())
    from scipy.special import erf

    phi = erf(math.sqrt(2.0) * np.asarray(pressure, float) / (np.asarray(reduced_modulus, float) * s))
    return phi, 0.5 * phi * band.lambda_short_m


@dataclass
class PatchSet:
    """The contact patches of the hysteresis solution at one solved speed."""

    speed_m_s: float
    widths_m: np.ndarray
    pressures_Pa: np.ndarray
    #: each patch's pressure samples on an even grid, in the rubber's direction of motion (+x):
    #: with a finer scale, its micro contacts are then resolved along the patch (point 5c)
    profiles: list | None = None

    def samples(self):
        """(patch index, pressure, width share dx, distance past the leading edge) of every pressure
        sample of ``profiles``, made once per patch set (point 5c)."""
        cached = self.__dict__.get("_samples")
        if cached is None:
            w = self.widths_m
            n = np.array([len(q) for q in self.profiles])
            j = np.repeat(np.arange(w.size), n)
            dx = w[j] / n[j]
            # the rubber moves in +x: a sample's centre is (k + 1/2) dx past the leading edge
            first = np.repeat(np.cumsum(n) - n, n)
            position = (np.arange(j.size) - first + 0.5) * dx
            cached = self.__dict__["_samples"] = (j, np.concatenate(self.profiles).astype(float), dx, position)
        return cached


def _micro_contacts(p, v: float, micro, modulus_of, band_modulus):
    """(contact share phi, micro-contact half-width b, drainage height) of the finer scale at the
    pressures ``p`` (docstring, points 5 and 5b)."""
    if isinstance(micro, SelfAffineBand):
        phi, b = persson_contact(p, micro, band_modulus)
        return np.asarray(phi, float), np.asarray(b, float), 2.0 * math.sqrt(2.0 * micro.height_variance())
    E_micro = float(np.asarray(modulus_of(np.array([v / micro.wavelength_m])), float)[0])  # one frequency
    phi, b = westergaard_contact(p, micro.wavelength_m, micro.amplitude_m, E_micro / (1.0 - micro.poisson ** 2))
    return np.asarray(phi, float), np.asarray(b, float), 2.0 * micro.amplitude_m  # a sine's 2 A


def _samples(v: float, patches: PatchSet, resolved: bool):
    """(patch index, pressure, width share dx, elapsed time since the patch's leading edge or None)
    per evaluation point: each patch's pressure samples when resolved (point 5c), else the patch."""
    if not resolved:
        return np.arange(patches.widths_m.size), patches.pressures_Pa, patches.widths_m, None
    j, p_at, dx, position = patches.samples()
    return j, p_at, dx, position / v


def evaluate(v: float, patches: PatchSet, liquid: Liquid, modulus_of, geometry: str = "disc",
             start_film_m: float = math.inf, micro: "MicroScale | SelfAffineBand | None" = None,
             band_modulus: float | None = None, drainage=None, shared: dict | None = None,
             frame: str = "substrate") -> dict:
    """alpha at sliding speed v (m/s) on one patch set, with the per-patch diagnostics.
    ``modulus_of(f)`` gives E' (Pa) at frequency f (Hz); ``micro`` the finer scale inside the
    patches (docstring, point 5), None for one scale; ``band_modulus`` the band's E* at v when
    already known (``SelfAffineBand.effective_modulus``). With a finer scale and the patches'
    pressure profiles the micro contacts are resolved along each patch (point 5c); the
    rupture diagnostics (h_r_m, t_s_s, v_d_m_s) are then per pressure sample. ``drainage(v, patches,
    band_modulus)``: each patch's drained share of its dry contact (point 9, ``labfric.models.squeeze_rough``),
    None for a texture that drains at once; its optional attribute ``sealed`` (same arguments) says
    which patches' texture percolates and keeps sealed pools (``sealed_share``, a diagnostic). ``shared``: a dict that keeps the liquid's independent part
    (the samples, the micro contacts, E' per patch) per patch set and speed for the next liquid.
    ``frame``: where the finer scale's crests are (point 10): ``substrate`` (the default: the
    multi-indenter's micro wave and granite's band are the substrate's; each crest is fixed in the
    substrate frame and the rubber streams over it, ``crest_dry_fraction``) or ``rubber`` (the crests
    travel with the rubber through the macro patch, points 4 and 5c: a rough rubber on a smooth
    substrate). One scale: the macro patch is the crest, and both frames are point 4."""
    if frame not in FRAMES:
        raise InputError(f"squeeze-out: frame must be one of {', '.join(FRAMES)}, got {frame!r}")
    w, p = patches.widths_m, patches.pressures_Pa
    out = {"alpha": 0.0, "h_r_m": np.full(w.shape, np.nan), "t_s_s": np.full(w.shape, np.inf),
           "v_d_m_s": np.zeros(w.shape), "t_c_s": w / v, "below_molecule": 0, "above_sound": 0,
           "held_by_surfactant": 0, "phi": np.ones(w.shape), "w_m": w, "dry_share_of_patch_area": 0.0,
           "dry_share": 0.0, "drained_share": 1.0, "sealed_share": 0.0, "t_pass_s": w / v}
    if w.size == 0:
        return out
    a = 0.5 * w
    key = (id(patches), float(v), id(micro), band_modulus)
    geo = shared.get(key) if shared is not None else None
    if geo is None:  # the contact mechanics: the same for every liquid
        j, p_at, dx, elapsed = _samples(v, patches, micro is not None and patches.profiles is not None)
        geo = {"j": j, "p_at": p_at, "dx": dx, "elapsed": elapsed, "phi": np.ones(p_at.shape), "b": a[j],
               "p_local": p_at, "full": None, "height": None, "band_modulus": band_modulus}
        if micro is not None:
            if isinstance(micro, SelfAffineBand) and band_modulus is None:
                geo["band_modulus"] = micro.effective_modulus(v, modulus_of)
            phi, b_micro, height = _micro_contacts(p_at, v, micro, modulus_of, geo["band_modulus"])
            full = phi >= 1.0  # full micro contact: the patch is one contact again
            geo.update(phi=phi, b=np.where(full, a[j], b_micro), p_local=p_at / np.maximum(phi, 1e-12), full=full,
                       height=height)
        geo["real"] = geo["phi"] * geo["dx"]  # the real contact, dry run and wet run alike (point 6)
        geo["phi_patch"] = np.bincount(j, weights=geo["real"], minlength=w.size) / w
        if shared is not None:
            shared[key] = geo
    j, dx, elapsed, phi, b, p_local = geo["j"], geo["dx"], geo["elapsed"], geo["phi"], geo["b"], geo["p_local"]
    band_modulus, real = geo["band_modulus"], geo["real"]
    # on a substrate crest the macro patch's bulk film is the macro inlet's (nm, far below the micro
    # height): the rubber reaches each crest with the valley's film and squeezes it there alone (point 10)
    crest = micro is not None and frame == "substrate"
    t_bulk, start = np.zeros(j.shape), start_film_m
    if micro is not None:
        full, height = geo["full"], geo["height"]
        if not crest:
            # the macro patch drains the bulk liquid down to the micro peak-to-valley height (its mean
            # pressure); the time goes as the viscosity: its unit-viscosity value once for all liquids
            if "t_bulk" not in geo or geo["t_bulk"][0] != (start_film_m, geometry):
                geo["t_bulk"] = ((start_film_m, geometry),
                                 np.where(full, 0.0, squeeze_time(height, p[j], 1.0, a[j], start_film_m, geometry)))
            t_bulk = liquid.viscosity_Pa_s * geo["t_bulk"][1]
        start = np.where(full, start_film_m, height)
    out["phi"] = geo["phi_patch"]
    if liquid.spreading_N_m >= 0.0:
        return out
    h_r = rupture_thickness(liquid.spreading_N_m, p_local, liquid.molecule_m)
    thin = h_r < liquid.molecule_m
    h_r = np.where(thin, liquid.molecule_m, h_r)
    held = h_r <= (liquid.stable_film_m or 0.0)  # the adsorbed layers stop the film before it ruptures
    # the finer scale's contacts are strips (a sine's Westergaard ridges; a line scan's band in plane
    # strain): their film drains sideways (k = 4); a single-scale patch drains like the macro patch
    micro_geometry = "strip" if micro is not None else geometry
    t_thin = squeeze_time(h_r, p_local, liquid.viscosity_Pa_s, b, start, micro_geometry)
    t_s = np.where(held, np.inf, t_bulk + t_thin)  # t_bulk: 0 on a substrate crest
    if "E" not in geo:  # asked only where a film ruptures (as before: E' may warn outside its data)
        geo["E"] = np.asarray(modulus_of(v / (2.0 * w)), float)[j]  # per patch, then per sample
    E = geo["E"]
    v_d = dewetting_speed(liquid.spreading_N_m, h_r, liquid.viscosity_Pa_s, E)
    if crest:  # each crest fixed in the substrate frame: ruptured within one passage, held by its front
        f = crest_dry_fraction(v, t_s, b, v_d)
        out["t_pass_s"] = crest_passage_time(b, v)
    elif elapsed is None:
        f = patch_dry_fraction(w / v, t_s, b / v_d)  # the dry share of each patch's real (micro) contacts
    else:  # the dry share where the rubber is now: ruptured t_s ago or not yet, its dry patch (r / b)^2
        f = np.where(elapsed > t_s, np.clip((elapsed - t_s) * v_d / b, 0.0, 1.0) ** 2, 0.0)
    if drainage is not None:  # only the share of the dry contact that the texture's drainage has formed (point 9)
        drained = np.asarray(drainage(v, patches, band_modulus), float)
        out["drained_share"] = float((real * drained[j]).sum() / real.sum()) if real.sum() > 0 else 0.0
        f = f * drained[j]
        sealed_of = getattr(drainage, "sealed", None)  # which patches' texture percolates (point 9)
        if sealed_of is not None and real.sum() > 0:
            sealed = np.asarray(sealed_of(v, patches, band_modulus), bool)
            out["sealed_share"] = float(real[sealed[j]].sum() / real.sum())

    def patches_with(mask):
        return int(np.count_nonzero(np.bincount(j[mask], minlength=w.size)))

    dry_share = float((real * f).sum() / real.sum()) if real.sum() > 0 else 0.0
    out.update(alpha=liquid.work_ratio * dry_share, dry_share=dry_share,
               dry_share_of_patch_area=float((real * f).sum() / w.sum()), h_r_m=h_r, t_s_s=t_s, v_d_m_s=v_d,
               below_molecule=patches_with(thin), held_by_surfactant=patches_with(held),
               above_sound=patches_with(v_d > liquid.sound_speed_m_s) if liquid.sound_speed_m_s else 0)
    return out


def band_modulus(band: SelfAffineBand, v: float, modulus_of, shared: dict | None = None) -> float:
    """The band's E* at the speed v (``SelfAffineBand.effective_modulus``), kept in ``shared`` for the
    step's next liquid and its drainage."""
    key = ("band_modulus", id(band), float(v))
    if shared is None:
        return band.effective_modulus(v, modulus_of)
    if key not in shared:
        shared[key] = band.effective_modulus(v, modulus_of)
    return shared[key]


def speed_brackets(speeds, sets: list[PatchSet]) -> list[tuple[float, int, int]]:
    """Per speed v: (v, lo, hi), the indices of the patch sets (``sets`` sorted by speed) solved
    around v in log speed, which ``alpha_curve`` interpolates between (the nearest one twice
    outside their range)."""
    solved = np.log10([s.speed_m_s for s in sets])
    brackets = []
    for v in np.asarray(speeds, float):
        j = int(np.searchsorted(solved, math.log10(v)))
        brackets.append((float(v), max(0, min(j - 1, len(sets) - 1)), min(j, len(sets) - 1)))
    return brackets


def alpha_curve(speeds, patch_sets: list[PatchSet], liquid: Liquid, modulus_of, geometry: str = "disc",
                start_film_m: float = math.inf, micro: "MicroScale | SelfAffineBand | None" = None,
                drainage=None, shared: dict | None = None, frame: str = "substrate") -> dict:
    """alpha(v) at ``speeds`` from patch sets solved at several speeds (module docstring, point 5),
    with per-speed diagnostics and counts of out-of-range points. ``shared``: a dict kept across the
    liquids of one step (``evaluate``; the band's E* per speed)."""
    sets = sorted(patch_sets, key=lambda s: s.speed_m_s)
    if not sets:
        raise InputError("squeeze-out: no contact patches (the hysteresis solution has no loaded points)")
    solved = np.log10([s.speed_m_s for s in sets])
    rows, outside = [], []
    for v, lo, hi in speed_brackets(speeds, sets):
        lv = math.log10(v)
        if lv < solved[0] - 1e-9 or lv > solved[-1] + 1e-9:
            outside.append(float(v))
        E_band = band_modulus(micro, v, modulus_of, shared) if isinstance(micro, SelfAffineBand) else None
        weight = 0.0 if hi == lo else float(np.clip((lv - solved[lo]) / (solved[hi] - solved[lo]), 0.0, 1.0))
        # at a solved speed one neighbour has the whole weight: the other is not evaluated ((1 - w) a + w b
        # is then exactly the one evaluated)
        a = evaluate(v, sets[lo], liquid, modulus_of, geometry, start_film_m, micro, E_band, drainage, shared,
                     frame) \
            if weight < 1.0 else None
        b = evaluate(v, sets[hi], liquid, modulus_of, geometry, start_film_m, micro, E_band, drainage, shared,
                     frame) \
            if weight > 0.0 else a
        a = b if a is None else a
        near = a if weight < 0.5 else b
        finite = np.isfinite(near["t_s_s"])
        rows.append({"speed_m_s": float(v), "alpha_predicted": (1 - weight) * a["alpha"] + weight * b["alpha"],
                     # the dry share of the real contact f (point 6); alpha = work_ratio f (point 8)
                     "dry_share": (1 - weight) * a["dry_share"] + weight * b["dry_share"],
                     # the share of the dry contact formed once the texture drained (point 9; 1 without it)
                     "drained_share": (1 - weight) * a["drained_share"] + weight * b["drained_share"],
                     # the share of the real contact in patches whose texture percolates and seals pools
                     # (point 9; 0 without drainage): what makes the granite's drained share rise with speed
                     "sealed_share": (1 - weight) * a["sealed_share"] + weight * b["sealed_share"],
                     "work_ratio": liquid.work_ratio,
                     # the self-affine band's E* at this speed (point 5b; None without a band)
                     "band_modulus_Pa": E_band,
                     "patches": int(near["t_c_s"].size),
                     "micro_contact_share": float((near["phi"] * near["w_m"]).sum() / near["w_m"].sum())
                     if near["w_m"].size else None,
                     # the dry real contact over the patches' whole area (diagnostic; alpha is over the real contact)
                     "dry_share_of_patch_area": (1 - weight) * a["dry_share_of_patch_area"]
                     + weight * b["dry_share_of_patch_area"],
                     "h_rupture_min_m": float(np.nanmin(near["h_r_m"])) if finite.any() else None,
                     "h_rupture_max_m": float(np.nanmax(near["h_r_m"])) if finite.any() else None,
                     "squeeze_time_min_s": float(near["t_s_s"][finite].min()) if finite.any() else None,
                     "squeeze_time_max_s": float(near["t_s_s"][finite].max()) if finite.any() else None,
                     "contact_time_min_s": float(near["t_c_s"].min()) if near["t_c_s"].size else None,
                     "contact_time_max_s": float(near["t_c_s"].max()) if near["t_c_s"].size else None,
                     # the film's passage over one crest (point 10; the patch's w / v without a substrate crest)
                     "crest_time_min_s": float(np.min(near["t_pass_s"])) if np.size(near["t_pass_s"]) else None,
                     "crest_time_max_s": float(np.max(near["t_pass_s"])) if np.size(near["t_pass_s"]) else None,
                     "dewetting_speed_max_m_s": float(near["v_d_m_s"].max()) if finite.any() else None,
                     "patches_below_molecule": near["below_molecule"],
                     "patches_above_sound_speed": near["above_sound"],
                     "patches_held_by_surfactant": near["held_by_surfactant"],
                     "within_solved_speeds": float(v) not in outside})
    return {"points": rows, "outside_solved_speeds": outside,
            "solved_speeds_m_s": [s.speed_m_s for s in sets]}
