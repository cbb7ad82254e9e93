/* ----------------------------------------------------------------------
   clayflow/table: a LAMMPS pair style, loaded as a plugin, for clay platelets
   modelled as rigid arrays of spheres (de Bono & McDowell 2022, section 4).

   Per pair of sphere types (I,J):
     normal force F_N(r) (positive = repulsive) and energy E(r) interpolated
     linearly on the points of a `pair_style table`-format file section,
     zero at and beyond the pair's cutoff;
     tangential force from a linear spring k_t on the tangential displacement
     accumulated while the pair interacts (r < cutoff), reset when it leaves,
     kept in the current tangent plane every step (projected, magnitude
     preserved) and limited (mode coulomb) to
         |F_s| <= F_s0 + mu_s * max(F_N, 0)   (a tensile contact keeps F_s0),
     or (mode coulomb-lowers, the paper's F_S,0 + mu F_N read literally)
         |F_s| <= max(F_s0 + mu_s * F_N, 0)   (tension lowers the limit),
     the spring being rescaled on slip so that k_t |s| equals the limit.
     No damping. Relative tangential velocity at the pair midpoint;
     torques on both spheres from the tangential force at the midpoint.

   Syntax (units are those of the deck; clayflow uses units micro):
     pair_style clayflow/table
     pair_coeff I J file KEYWORD cutoff none
     pair_coeff I J file KEYWORD cutoff spring  k_t
     pair_coeff I J file KEYWORD cutoff coulomb k_t mu_s [F_s0]
     pair_coeff I J file KEYWORD cutoff coulomb-lowers k_t mu_s [F_s0]

   The tangential history lives in LAMMPS's own fix NEIGH_HISTORY (id
   NEIGH_HISTORY_CLAYFLOW), used the way pair granular uses it, so it survives
   neighbour-list rebuilds and atoms migrating between MPI ranks.
   Written from scratch for clayflow; compiled against the headers shipped in
   the LAMMPS Python wheel (clayflow/engine/plugin.py; plugin/build.sh in a deck).
------------------------------------------------------------------------- */

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "fix.h"
#include "force.h"
#include "lammps.h"
#include "memory.h"
#include "modify.h"
#include "neigh_list.h"
#include "neighbor.h"
#include "pair.h"
#include "update.h"
#include "utils.h"

#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

// ---------------------------------------------------------------------------
// The plugin interface (src/lammpsplugin.h of LAMMPS, not shipped with the
// wheel): declared here with the same layout as LAMMPS 22 Jul 2025.
extern "C" {
typedef void *(lammpsplugin_factory1)(void *);
typedef void *(lammpsplugin_factory2)(void *, int, char **);
typedef struct {
  const char *version;
  const char *style;
  const char *name;
  const char *info;
  const char *author;
  union {
    lammpsplugin_factory1 *v1;
    lammpsplugin_factory2 *v2;
  } creator;
  void *handle;
} lammpsplugin_t;
typedef void (*lammpsplugin_regfunc)(lammpsplugin_t *, void *);
void lammpsplugin_init(void *, void *, void *);
}

// ---------------------------------------------------------------------------
// fix NEIGH_HISTORY lives in liblammps, but its header is not shipped with the
// wheel. Only its leading public data members are used here, declared in the
// order of src/fix_neigh_history.h; the layout is checked at run time (see
// check_history_layout) so a mismatching LAMMPS stops with an error instead of
// corrupting memory. The destructor is declared (never defined here) so that
// no vtable or typeinfo for this class is emitted in the plugin.
namespace LAMMPS_NS {
class FixNeighHistory : public Fix {
 public:
  int nlocal_neigh;       // nlocal at last neighbour build
  int nall_neigh;         // nlocal + nghost at last neighbour build
  int use_bit_flag;       // whether the neighbour list carries a history bit
  int **firstflag;        // per atom, per neighbour: 1 = history is live
  double **firstvalue;    // per atom, per neighbour: dnum history values
  class Pair *pair;       // the pair style whose list holds the history
  ~FixNeighHistory() override;
};
}    // namespace LAMMPS_NS

using namespace LAMMPS_NS;

#ifndef CLAYFLOW_LAMMPS_VERSION
#define CLAYFLOW_LAMMPS_VERSION nullptr
#endif
#ifndef CLAYFLOW_PLUGIN_TAG
#define CLAYFLOW_PLUGIN_TAG "dev"
#endif

namespace {

const char *const PAIR_NAME = "clayflow/table";
const char *const FIX_ID = "NEIGH_HISTORY_CLAYFLOW";
const char *const DUMMY_ID = "NEIGH_HISTORY_CLAYFLOW_DUMMY";
constexpr int NHISTORY = 3;

enum Mode { NONE = 0, SPRING = 1, COULOMB = 2, COULOMB_LOWERS = 3 };

struct Table {
  std::string file, keyword;
  int n = 0;
  bool uniform = false;
  double rlo = 0.0, rhi = 0.0, invdr = 0.0;
  std::vector<double> r, e, f;
};

class PairClayflowTable : public Pair {
 public:
  PairClayflowTable(LAMMPS *lmp);
  ~PairClayflowTable() override;
  void compute(int, int) override;
  void settings(int, char **) override;
  void coeff(int, char **) override;
  void init_style() override;
  double init_one(int, int) override;
  double single(int, int, int, int, double, double, double, double &) override;
  double memory_usage() override;
  void *extract(const char *, int &) override;

 private:
  std::vector<Table> tables;
  int **tabindex = nullptr, **mode = nullptr;
  double **cut = nullptr, **kt = nullptr, **mu = nullptr, **fs0 = nullptr;
  FixNeighHistory *fix_history = nullptr;
  int use_history = 0;
  int layout_checked = 0;

  void allocate();
  void add_dummy_fix();
  int read_table(const std::string &file, const std::string &keyword);
  void check_history_layout();

  // segment k and weight w of r on the table's points: value = v[k] + w (v[k+1] - v[k])
  static inline int segment(const Table &t, double r, double &w)
  {
    int k;
    if (t.uniform) {
      k = static_cast<int>((r - t.rlo) * t.invdr);
    } else {
      k = static_cast<int>(std::upper_bound(t.r.begin(), t.r.end(), r) - t.r.begin()) - 1;
    }
    if (k < 0) k = 0;
    if (k > t.n - 2) k = t.n - 2;
    w = t.uniform ? (r - t.r[k]) * t.invdr : (r - t.r[k]) / (t.r[k + 1] - t.r[k]);
    return k;
  }
};

/* ---------------------------------------------------------------------- */

PairClayflowTable::PairClayflowTable(LAMMPS *lmp) : Pair(lmp)
{
  single_enable = 1;
  restartinfo = 0;    // tables are external files: re-issue pair_style/pair_coeff after read_restart
  writedata = 0;
  no_virial_fdotr_compute = 1;    // virial tallied per pair (non-central forces)
  beyond_contact = 1;    // fix NEIGH_HISTORY keeps history for every listed pair, not only r < radsum
  nondefault_history_transfer = 0;    // the history vector is antisymmetric: j sees -s
  // placeholder for the history fix, so that it sits in the fix list where the
  // pair style was defined (before fix rigid etc.), as pair granular does
  if (domain->box_exist) add_dummy_fix();
}

PairClayflowTable::~PairClayflowTable()
{
  if (copymode) return;
  if (fix_history) {
    if (modify->get_fix_by_id(FIX_ID)) modify->delete_fix(FIX_ID);
  } else if (modify->get_fix_by_id(DUMMY_ID)) {
    modify->delete_fix(DUMMY_ID);
  }
  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(cutsq);
    memory->destroy(tabindex);
    memory->destroy(mode);
    memory->destroy(cut);
    memory->destroy(kt);
    memory->destroy(mu);
    memory->destroy(fs0);
  }
}

void PairClayflowTable::add_dummy_fix()
{
  if (!modify->get_fix_by_id(DUMMY_ID) && !modify->get_fix_by_id(FIX_ID))
    modify->add_fix(std::string(DUMMY_ID) + " all DUMMY");
}

/* ---------------------------------------------------------------------- */

void PairClayflowTable::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);

  double **x = atom->x;
  double **v = atom->v;
  double **f = atom->f;
  int *type = atom->type;
  const int nlocal = atom->nlocal;
  const int newton_pair = force->newton_pair;
  double *special_lj = force->special_lj;
  const bool rotation = (atom->omega_flag && atom->torque_flag);
  double **omega = rotation ? atom->omega : nullptr;
  double **torque = rotation ? atom->torque : nullptr;
  const double dt = update->dt;
  const int historyupdate = update->setupflag ? 0 : 1;

  const int inum = list->inum;
  int *ilist = list->ilist;
  int *numneigh = list->numneigh;
  int **firstneigh = list->firstneigh;
  int **firsttouch = nullptr;
  double **firsthistory = nullptr;
  if (use_history) {
    if (!layout_checked) check_history_layout();
    firsttouch = fix_history->firstflag;
    firsthistory = fix_history->firstvalue;
  }

  for (int ii = 0; ii < inum; ii++) {
    const int i = ilist[ii];
    const int itype = type[i];
    const double xtmp = x[i][0], ytmp = x[i][1], ztmp = x[i][2];
    int *jlist = firstneigh[i];
    const int jnum = numneigh[i];
    int *touch = use_history ? firsttouch[i] : nullptr;
    double *allhistory = use_history ? firsthistory[i] : nullptr;

    for (int jj = 0; jj < jnum; jj++) {
      int j = jlist[jj];
      const double factor_lj = special_lj[sbmask(j)];
      j &= NEIGHMASK;
      const int jtype = type[j];

      const double delx = xtmp - x[j][0];
      const double dely = ytmp - x[j][1];
      const double delz = ztmp - x[j][2];
      const double rsq = delx * delx + dely * dely + delz * delz;
      const int m = mode[itype][jtype];

      if (rsq >= cutsq[itype][jtype] || factor_lj == 0.0) {
        if (use_history) {
          touch[jj] = 0;
          double *h = &allhistory[NHISTORY * jj];
          h[0] = h[1] = h[2] = 0.0;
        }
        continue;
      }

      const double r = std::sqrt(rsq);
      const Table &tb = tables[tabindex[itype][jtype]];
      if (r < tb.rlo)
        error->one(FLERR, "Pair clayflow/table: distance {:.8g} < table inner cutoff {:.8g} for types {} {} (file {})",
                   r, tb.rlo, itype, jtype, tb.file);
      double w;
      const int kseg = segment(tb, r, w);
      const double fn = tb.f[kseg] + w * (tb.f[kseg + 1] - tb.f[kseg]);
      const double rinv = 1.0 / r;
      const double nx = delx * rinv, ny = dely * rinv, nz = delz * rinv;

      // normal force on i (along n = (x_i - x_j)/r, positive = repulsive)
      double fx = fn * nx, fy = fn * ny, fz = fn * nz;

      // a Coulomb limit of zero (tensile F_N without offset, or one that tension cancels):
      // no tangential force, no spring
      const bool limited = (m == COULOMB || m == COULOMB_LOWERS);
      const double limit = (m == COULOMB)
          ? fs0[itype][jtype] + mu[itype][jtype] * std::max(fn, 0.0)
          : (m == COULOMB_LOWERS) ? std::max(fs0[itype][jtype] + mu[itype][jtype] * fn, 0.0) : 0.0;
      if (limited && !(limit > 0.0)) {
        touch[jj] = 0;
        double *h = &allhistory[NHISTORY * jj];
        h[0] = h[1] = h[2] = 0.0;
      } else if (m != NONE) {
        touch[jj] = 1;
        double *h = &allhistory[NHISTORY * jj];

        // relative velocity of i with respect to j at the pair midpoint
        double vr1 = v[i][0] - v[j][0];
        double vr2 = v[i][1] - v[j][1];
        double vr3 = v[i][2] - v[j][2];
        const double vnn = vr1 * nx + vr2 * ny + vr3 * nz;
        double vt1 = vr1 - vnn * nx, vt2 = vr2 - vnn * ny, vt3 = vr3 - vnn * nz;
        if (rotation) {
          const double half = 0.5 * r;
          const double w1 = omega[i][0] + omega[j][0];
          const double w2 = omega[i][1] + omega[j][1];
          const double w3 = omega[i][2] + omega[j][2];
          // subtract (r/2) (omega_i + omega_j) x n
          vt1 -= half * (w2 * nz - w3 * ny);
          vt2 -= half * (w3 * nx - w1 * nz);
          vt3 -= half * (w1 * ny - w2 * nx);
        }

        if (historyupdate) {
          // keep the spring in the current tangent plane, preserving its length
          const double rsht = h[0] * nx + h[1] * ny + h[2] * nz;
          if (rsht != 0.0) {
            const double hh = h[0] * h[0] + h[1] * h[1] + h[2] * h[2];
            h[0] -= rsht * nx;
            h[1] -= rsht * ny;
            h[2] -= rsht * nz;
            const double pp = h[0] * h[0] + h[1] * h[1] + h[2] * h[2];
            const double scale = (pp > 0.0) ? std::sqrt(hh / pp) : 0.0;
            h[0] *= scale;
            h[1] *= scale;
            h[2] *= scale;
          }
          h[0] += dt * vt1;
          h[1] += dt * vt2;
          h[2] += dt * vt3;
        }

        const double k = kt[itype][jtype];
        double fs1 = -k * h[0], fs2 = -k * h[1], fs3 = -k * h[2];
        if (limited) {
          const double fsq = fs1 * fs1 + fs2 * fs2 + fs3 * fs3;
          if (fsq > limit * limit) {
            const double scale = limit / std::sqrt(fsq);    // slip: k_t |s| = limit (limit > 0 here)
            h[0] *= scale;
            h[1] *= scale;
            h[2] *= scale;
            fs1 *= scale;
            fs2 *= scale;
            fs3 *= scale;
          }
        }

        fx += fs1;
        fy += fs2;
        fz += fs3;

        if (rotation) {
          // tangential force at the midpoint: the same torque on i and on j,
          // -(r/2) n x F_s
          const double half = 0.5 * r * factor_lj;
          const double t1 = -half * (ny * fs3 - nz * fs2);
          const double t2 = -half * (nz * fs1 - nx * fs3);
          const double t3 = -half * (nx * fs2 - ny * fs1);
          torque[i][0] += t1;
          torque[i][1] += t2;
          torque[i][2] += t3;
          if (newton_pair || j < nlocal) {
            torque[j][0] += t1;
            torque[j][1] += t2;
            torque[j][2] += t3;
          }
        }
      } else if (use_history) {
        touch[jj] = 0;
      }

      fx *= factor_lj;
      fy *= factor_lj;
      fz *= factor_lj;
      f[i][0] += fx;
      f[i][1] += fy;
      f[i][2] += fz;
      if (newton_pair || j < nlocal) {
        f[j][0] -= fx;
        f[j][1] -= fy;
        f[j][2] -= fz;
      }
      if (evflag) {
        const double en = eflag_either ? tb.e[kseg] + w * (tb.e[kseg + 1] - tb.e[kseg]) : 0.0;
        ev_tally_xyz(i, j, nlocal, newton_pair, factor_lj * en, 0.0, fx, fy, fz, delx, dely, delz);
      }
    }
  }
}

/* ----------------------------------------------------------------------
   fix NEIGH_HISTORY's members are declared here by hand: right after a
   neighbour build its counters must equal this rank's atom counts
------------------------------------------------------------------------- */

void PairClayflowTable::check_history_layout()
{
  const int nall = atom->nlocal + atom->nghost;
  if (neighbor->ago == 0) {
    int bad = (fix_history->pair != this) || (fix_history->nlocal_neigh != atom->nlocal) ||
        (fix_history->nall_neigh != nall) ||
        (atom->nlocal > 0 && list->inum > 0 && fix_history->firstflag == nullptr);
    int anybad = 0;
    MPI_Allreduce(&bad, &anybad, 1, MPI_INT, MPI_MAX, world);
    if (anybad)
      error->all(FLERR,
                 "Pair clayflow/table: fix NEIGH_HISTORY does not have the layout this plugin was "
                 "compiled for (LAMMPS {}); rebuild the plugin for this LAMMPS version",
                 CLAYFLOW_LAMMPS_VERSION ? CLAYFLOW_LAMMPS_VERSION : "unknown");
    layout_checked = 1;
  }
}

/* ---------------------------------------------------------------------- */

void PairClayflowTable::allocate()
{
  allocated = 1;
  const int n = atom->ntypes;
  memory->create(setflag, n + 1, n + 1, "pair:setflag");
  memory->create(cutsq, n + 1, n + 1, "pair:cutsq");
  memory->create(tabindex, n + 1, n + 1, "pair:tabindex");
  memory->create(mode, n + 1, n + 1, "pair:mode");
  memory->create(cut, n + 1, n + 1, "pair:cut");
  memory->create(kt, n + 1, n + 1, "pair:kt");
  memory->create(mu, n + 1, n + 1, "pair:mu");
  memory->create(fs0, n + 1, n + 1, "pair:fs0");
  for (int i = 0; i <= n; i++)
    for (int j = 0; j <= n; j++) {
      setflag[i][j] = 0;
      tabindex[i][j] = -1;
      mode[i][j] = NONE;
      cut[i][j] = kt[i][j] = mu[i][j] = fs0[i][j] = 0.0;
    }
}

void PairClayflowTable::settings(int narg, char ** /*arg*/)
{
  if (narg != 0) error->all(FLERR, "Illegal pair_style clayflow/table command: it takes no arguments");
}

void PairClayflowTable::coeff(int narg, char **arg)
{
  const char *usage =
      "pair_coeff I J file KEYWORD cutoff none | spring k_t | coulomb[-lowers] k_t mu_s [F_s0]";
  if (narg < 6) error->all(FLERR, "Incorrect args for pair coefficients: {}", usage);
  if (!allocated) allocate();
  add_dummy_fix();

  int ilo, ihi, jlo, jhi;
  utils::bounds(FLERR, arg[0], 1, atom->ntypes, ilo, ihi, error);
  utils::bounds(FLERR, arg[1], 1, atom->ntypes, jlo, jhi, error);

  const int itable = read_table(arg[2], arg[3]);
  const Table &tb = tables[itable];
  const double cutone = utils::numeric(FLERR, arg[4], false, lmp);
  if (!(cutone > tb.rlo) || cutone > tb.rhi * (1.0 + 1e-12))
    error->all(FLERR, "Pair clayflow/table: cutoff {} outside the table range ({}, {}] of {} {}",
               cutone, tb.rlo, tb.rhi, tb.file, tb.keyword);

  const std::string smode = arg[5];
  int m;
  double k = 0.0, mus = 0.0, f0 = 0.0;
  if (smode == "none") {
    if (narg != 6) error->all(FLERR, "Incorrect args for pair coefficients: {}", usage);
    m = NONE;
  } else if (smode == "spring") {
    if (narg != 7) error->all(FLERR, "Incorrect args for pair coefficients: {}", usage);
    m = SPRING;
    k = utils::numeric(FLERR, arg[6], false, lmp);
  } else if (smode == "coulomb" || smode == "coulomb-lowers") {
    if (narg != 8 && narg != 9) error->all(FLERR, "Incorrect args for pair coefficients: {}", usage);
    m = (smode == "coulomb") ? COULOMB : COULOMB_LOWERS;
    k = utils::numeric(FLERR, arg[6], false, lmp);
    mus = utils::numeric(FLERR, arg[7], false, lmp);
    if (narg == 9) f0 = utils::numeric(FLERR, arg[8], false, lmp);
  } else {
    error->all(FLERR, "Pair clayflow/table: unknown tangential mode {}: {}", smode, usage);
  }
  if (m != NONE && !(k > 0.0)) error->all(FLERR, "Pair clayflow/table: k_t must be > 0, got {}", k);
  if (mus < 0.0 || f0 < 0.0)
    error->all(FLERR, "Pair clayflow/table: mu_s and F_s0 must be >= 0, got {} {}", mus, f0);

  int count = 0;
  for (int i = ilo; i <= ihi; i++)
    for (int j = std::max(jlo, i); j <= jhi; j++) {
      tabindex[i][j] = itable;
      cut[i][j] = cutone;
      mode[i][j] = m;
      kt[i][j] = k;
      mu[i][j] = mus;
      fs0[i][j] = f0;
      setflag[i][j] = 1;
      count++;
    }
  if (count == 0) error->all(FLERR, "Incorrect args for pair coefficients: no type pair matched");
}

/* ----------------------------------------------------------------------
   read one keyword section of a pair_style table file (rank 0), broadcast
   format: KEYWORD line, then "N n [R rlo rhi | RSQ rlo rhi] [FP a b]",
   then n lines "index r energy force"
------------------------------------------------------------------------- */

int PairClayflowTable::read_table(const std::string &file, const std::string &keyword)
{
  for (std::size_t i = 0; i < tables.size(); i++)
    if (tables[i].file == file && tables[i].keyword == keyword) return static_cast<int>(i);

  Table t;
  t.file = file;
  t.keyword = keyword;
  int rflag = 0;    // 0: r from file, 1: R, 2: RSQ
  std::string why;
  if (comm->me == 0) {
    std::ifstream in(file);
    if (!in) why = "cannot open table file " + file;
    std::string line;
    bool found = false;
    while (why.empty() && std::getline(in, line)) {
      std::istringstream ls(line);
      std::string word;
      if ((ls >> word) && word == keyword) {
        found = true;
        break;
      }
    }
    if (why.empty() && !found) why = "no section " + keyword + " in " + file;
    if (why.empty()) {
      // parameter line
      while (std::getline(in, line)) {
        auto p = line.find_first_not_of(" \t\r");
        if (p != std::string::npos && line[p] != '#') break;
      }
      std::istringstream ls(line);
      std::string word;
      while (ls >> word) {
        if (word == "N") {
          ls >> t.n;
        } else if (word == "R" || word == "RSQ") {
          rflag = (word == "R") ? 1 : 2;
          ls >> t.rlo >> t.rhi;
        } else if (word == "FP") {
          double a, b;
          ls >> a >> b;
        } else {
          why = "unsupported table parameter '" + word + "' in " + file + " " + keyword;
          break;
        }
      }
      if (why.empty() && t.n < 2) why = "table " + file + " " + keyword + " needs N >= 2";
    }
    if (why.empty()) {
      t.r.resize(t.n);
      t.e.resize(t.n);
      t.f.resize(t.n);
      int got = 0;
      while (got < t.n && std::getline(in, line)) {
        auto p = line.find_first_not_of(" \t\r");
        if (p == std::string::npos || line[p] == '#') continue;
        std::istringstream ls(line);
        long idx;
        if (!(ls >> idx >> t.r[got] >> t.e[got] >> t.f[got])) {
          why = "bad table line in " + file + " " + keyword + ": " + line;
          break;
        }
        got++;
      }
      if (why.empty() && got < t.n)
        why = "table " + file + " " + keyword + " ends after " + std::to_string(got) + " of " +
            std::to_string(t.n) + " points";
    }
  }
  int nwhy = static_cast<int>(why.size());
  MPI_Bcast(&nwhy, 1, MPI_INT, 0, world);
  if (nwhy) {
    why.resize(nwhy);
    MPI_Bcast(&why[0], nwhy, MPI_CHAR, 0, world);
    error->all(FLERR, "Pair clayflow/table: {}", why);
  }
  MPI_Bcast(&t.n, 1, MPI_INT, 0, world);
  MPI_Bcast(&rflag, 1, MPI_INT, 0, world);
  MPI_Bcast(&t.rlo, 1, MPI_DOUBLE, 0, world);
  MPI_Bcast(&t.rhi, 1, MPI_DOUBLE, 0, world);
  if (comm->me != 0) {
    t.r.resize(t.n);
    t.e.resize(t.n);
    t.f.resize(t.n);
  }
  MPI_Bcast(t.r.data(), t.n, MPI_DOUBLE, 0, world);
  MPI_Bcast(t.e.data(), t.n, MPI_DOUBLE, 0, world);
  MPI_Bcast(t.f.data(), t.n, MPI_DOUBLE, 0, world);

  // as pair_style table: R / RSQ replace the file's r values
  if (rflag == 1) {
    for (int i = 0; i < t.n; i++) t.r[i] = t.rlo + (t.rhi - t.rlo) * i / (t.n - 1);
  } else if (rflag == 2) {
    const double a = t.rlo * t.rlo, b = t.rhi * t.rhi;
    for (int i = 0; i < t.n; i++) t.r[i] = std::sqrt(a + (b - a) * i / (t.n - 1));
  }
  for (int i = 1; i < t.n; i++)
    if (!(t.r[i] > t.r[i - 1]))
      error->all(FLERR, "Pair clayflow/table: r values of {} {} are not strictly ascending", file,
                 keyword);
  t.rlo = t.r.front();
  t.rhi = t.r.back();
  const double dr = (t.rhi - t.rlo) / (t.n - 1);
  t.uniform = true;
  for (int i = 0; i < t.n; i++)
    if (std::fabs(t.r[i] - (t.rlo + dr * i)) > 1e-9 * dr) {
      t.uniform = false;
      break;
    }
  t.invdr = 1.0 / dr;
  tables.push_back(std::move(t));
  return static_cast<int>(tables.size()) - 1;
}

/* ---------------------------------------------------------------------- */

void PairClayflowTable::init_style()
{
  use_history = 0;
  const int n = atom->ntypes;
  for (int i = 1; i <= n; i++)
    for (int j = i; j <= n; j++)
      if (setflag[i][j] && mode[i][j] != NONE) use_history = 1;

  if (use_history) {
    if (!atom->tag_enable) error->all(FLERR, "Pair clayflow/table with a tangential law needs atom IDs");
    if (comm->ghost_velocity == 0)
      error->all(FLERR, "Pair clayflow/table with a tangential law requires comm_modify vel yes");
    neighbor->add_request(this, NeighConst::REQ_HISTORY);
    if (fix_history == nullptr) {
      if (modify->get_fix_by_id(FIX_ID))
        error->all(FLERR, "Pair clayflow/table: fix {} already exists: only one clayflow/table "
                   "instance (e.g. not twice in one hybrid) is supported", FIX_ID);
      add_dummy_fix();
      Fix *fix = modify->replace_fix(DUMMY_ID, std::string(FIX_ID) + " all NEIGH_HISTORY " +
                                         std::to_string(NHISTORY), 0);
      if (!fix || std::strcmp(fix->style, "NEIGH_HISTORY") != 0)
        error->all(FLERR, "Pair clayflow/table could not create fix NEIGH_HISTORY");
      fix_history = static_cast<FixNeighHistory *>(fix);
      fix_history->pair = this;
    } else {
      Fix *fix = modify->get_fix_by_id(FIX_ID);
      if (!fix) error->all(FLERR, "Pair clayflow/table lost its fix {}", FIX_ID);
      fix_history = static_cast<FixNeighHistory *>(fix);
      fix_history->pair = this;
    }
    layout_checked = 0;
  } else {
    neighbor->add_request(this);
  }
}

double PairClayflowTable::init_one(int i, int j)
{
  if (setflag[i][j] == 0)
    error->all(FLERR, "Pair clayflow/table: pair_coeff {} {} is not set (no mixing)", i, j);
  tabindex[j][i] = tabindex[i][j];
  cut[j][i] = cut[i][j];
  mode[j][i] = mode[i][j];
  kt[j][i] = kt[i][j];
  mu[j][i] = mu[i][j];
  fs0[j][i] = fs0[i][j];
  return cut[i][j];
}

/* ----------------------------------------------------------------------
   normal part only (pair_write, compute pair/local): returns E, fforce = F/r
------------------------------------------------------------------------- */

double PairClayflowTable::single(int, int, int itype, int jtype, double rsq, double,
                                 double factor_lj, double &fforce)
{
  fforce = 0.0;
  if (rsq >= cutsq[itype][jtype]) return 0.0;
  const double r = std::sqrt(rsq);
  const Table &tb = tables[tabindex[itype][jtype]];
  if (r < tb.rlo)
    error->one(FLERR, "Pair clayflow/table: distance {:.8g} < table inner cutoff {:.8g}", r, tb.rlo);
  double w;
  const int k = segment(tb, r, w);
  fforce = factor_lj * (tb.f[k] + w * (tb.f[k + 1] - tb.f[k])) / r;
  return factor_lj * (tb.e[k] + w * (tb.e[k + 1] - tb.e[k]));
}

double PairClayflowTable::memory_usage()
{
  double bytes = Pair::memory_usage();
  for (const auto &t : tables) bytes += 3.0 * t.n * sizeof(double);
  return bytes;
}

void *PairClayflowTable::extract(const char *str, int &dim)
{
  dim = 2;
  if (std::strcmp(str, "cut") == 0) return (void *) cut;
  if (std::strcmp(str, "k_t") == 0) return (void *) kt;
  if (std::strcmp(str, "mu_s") == 0) return (void *) mu;
  if (std::strcmp(str, "F_s0") == 0) return (void *) fs0;
  return nullptr;
}

Pair *creator(LAMMPS *lmp)
{
  return new PairClayflowTable(lmp);
}

}    // namespace

/* ---------------------------------------------------------------------- */

extern "C" __attribute__((visibility("default"))) void lammpsplugin_init(void *lmp, void *handle,
                                                                          void *regfunc)
{
  lammpsplugin_t plugin;
  auto register_plugin = (lammpsplugin_regfunc) regfunc;
  plugin.version = CLAYFLOW_LAMMPS_VERSION;
  plugin.style = "pair";
  plugin.name = PAIR_NAME;
  plugin.info = "clayflow/table pair style (table normal law + elastic-plastic tangential spring) " CLAYFLOW_PLUGIN_TAG;
  plugin.author = "clayflow";
  plugin.creator.v1 = (lammpsplugin_factory1 *) &creator;
  plugin.handle = handle;
  (*register_plugin)(&plugin, lmp);

  // LAMMPS keeps one process-wide plugin list and ignores a second load of the
  // same style (e.g. from a second LAMMPS instance in one Python process), which
  // would leave that instance without the style: register it there directly.
  auto *instance = static_cast<LAMMPS *>(lmp);
  auto *pair_map = instance->force->pair_map;
  if (pair_map->find(PAIR_NAME) == pair_map->end()) (*pair_map)[PAIR_NAME] = &creator;
}
