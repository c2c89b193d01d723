% Octave peer of GearRattle, as the paper computed it: ode23s (Rosenbrock, order 2) on each
% region's ODE, terminal events at x = +-b, a restart at every event, and the
% stroboscopic map at t = n T (time kept inside the forcing period).
%
%   octave-cli --no-gui -q bench/peers/ode23s_peer.m OUT.json [RELTOL] [CASES]
%
% CASES is e.g. "nonlinear:0.5,linear:2" (default: the six paper cases). Writes, per case,
% the status, entry counts, periods, wall seconds of one solve and x on t_j = j T / 2048 over the
% period after convergence. Octave 7 locates events by linear interpolation between two
% steps (ode_event_handler.m), so the switch times are only as good as the step size; that
% is part of what this peer measures.
1;

function p = make_params(law, alpha)
  % The defaults of docs/model.md (the paper's Table 1 plus GearRattle's choices).
  module = 2e-3; z_p = 25; z_g = 46; i_p = 1.39e-4; i_g = 1.63e-4;
  cos_pa = cos(20 * pi / 180);
  r_p = module * z_p * cos_pa / 2; r_g = module * z_g * cos_pa / 2;
  p.law = law; p.alpha = alpha;
  p.m = i_p * i_g / (i_g * r_p^2 + i_p * r_g^2);
  p.k = 1e8; p.b = 50e-6;
  p.c = 2 * 0.05 * sqrt(p.k * p.m);
  p.wn = sqrt(p.k / p.m);
  p.fm = 600; p.fp = abs(600 / alpha);
  p.w = 2 * pi * 20; p.T = 2 * pi / p.w;
end

function c = damping(p, region)
  if strcmp(p.law, 'linear') || region != 0
    c = p.c;
  else
    c = 0;
  end
end

function dy = rhs(t, y, p, region)
  spring = 0;
  if region > 0
    spring = p.k * (y(1) - p.b);
  elseif region < 0
    spring = p.k * (y(1) + p.b);
  end
  f = p.fm + p.fp * sin(p.w * t);
  dy = [y(2); (f - damping(p, region) * y(2) - spring) / p.m];
end

function [value, terminal, direction] = boundaries(t, y, p, region)
  % Free flight ends at x = +b going up or x = -b going down; contact when the
  % penetration returns to zero.
  if region == 0
    value = [y(1) - p.b; y(1) + p.b]; terminal = [true; true]; direction = [1; -1];
  elseif region > 0
    value = y(1) - p.b; terminal = true; direction = -1;
  else
    value = y(1) + p.b; terminal = true; direction = 1;
  end
end

% One forcing period from t = 0. With grid = true, also x at t_j = j T / n_grid.
function [x, v, region, stats] = run_period(p, x, v, region, stats, rtol, grid_wanted)
  t = 0;
  n_grid = 2048;
  while t < p.T
    k_eff = p.k * (region != 0);
    jac = [0, 1; -k_eff / p.m, -damping(p, region) / p.m];
    opts = odeset('RelTol', rtol, 'AbsTol', [rtol * p.b; rtol * p.b * p.wn], ...
                  'Jacobian', jac, 'Events', @(tt, yy) boundaries(tt, yy, p, region));
    if grid_wanted
      j = (floor(t / p.T * n_grid) + 1):(n_grid - 1);
      tspan = [t, j * p.T / n_grid, p.T];
    else
      tspan = [t, p.T];
    end
    [ts, ys, te, ye, ie] = ode23s(@(tt, yy) rhs(tt, yy, p, region), tspan, [x; v], opts);
    stats.segments += 1;
    if isempty(te)
      t_end = p.T; y_end = ys(end, :);
    else
      t_end = te(end); y_end = ye(end, :);
    end
    if grid_wanted
      % The first grid point of the segment is its start t if t is on the grid.
      keep = ts < t_end;
      jj = round(ts(keep) / p.T * n_grid);
      on_grid = abs(ts(keep) - jj * p.T / n_grid) <= 1e-12 * p.T;
      xs = ys(keep, 1);
      stats.grid_x(jj(on_grid) + 1) = xs(on_grid);
    end
    t = t_end; x = y_end(1); v = y_end(2);
    if isempty(te)
      break;
    end
    if region == 0
      if ie(end) == 1
        region = 1; x = p.b;
      else
        region = -1; x = -p.b;
      end
      if grid_wanted
        stats.entries(1 + (region > 0)) += 1;
      end
    else
      x = region * p.b; region = 0;
    end
  end
end

function r = steady_state(p, rtol)
  started = tic;
  x = 0; v = 0; region = 0;
  stats.segments = 0; stats.entries = [0, 0]; stats.grid_x = nan(1, 2048);
  strobe_tol = 1e-13;  % m, as the scipy peer; v: strobe_tol * w_n
  max_periods = 60;
  converged = false;
  for n = 1:max_periods
    x_before = x; v_before = v;
    [x, v, region, stats] = run_period(p, x, v, region, stats, rtol, false);
    if n >= 2 && abs(x - x_before) < strobe_tol && abs(v - v_before) < strobe_tol * p.wn
      converged = true;
      break;
    end
  end
  [~, ~, ~, stats] = run_period(p, x, v, region, stats, rtol, true);
  r.damping = p.law; r.alpha = p.alpha; r.converged = converged; r.periods = n;
  r.entries_driven = stats.entries(1); r.entries_driving = stats.entries(2);
  r.segments = stats.segments; r.grid_x_m = stats.grid_x;
  r.seconds = toc(started);
end

args = argv();
if numel(args) < 1
  error('usage: ode23s_peer.m OUT.json [RELTOL] [CASES]');
end
rtol = 1e-6;
if numel(args) >= 2
  rtol = str2double(args{2});
end
cases = {'nonlinear:0.5', 'nonlinear:0.996', 'nonlinear:2', ...
         'linear:0.5', 'linear:0.996', 'linear:2'};
if numel(args) >= 3
  cases = strsplit(args{3}, ',');
end
warning('off', 'all');  % each terminal event prints a warning in Octave 7
results = {};
for i = 1:numel(cases)
  parts = strsplit(cases{i}, ':');
  r = steady_state(make_params(parts{1}, str2double(parts{2})), rtol);
  printf('%-9s %6s converged %d periods %d entries %d/%d segments %d %.2f s\n', ...
         r.damping, parts{2}, r.converged, r.periods, r.entries_driving, r.entries_driven, ...
         r.segments, r.seconds);
  fflush(stdout);
  results{end + 1} = r;
end
doc.solver = 'Octave ode23s'; doc.rtol = rtol; doc.cases = results;
fid = fopen(args{1}, 'w');
fputs(fid, jsonencode(doc));
fclose(fid);
