// Each participant's order of presentation (mushra.h participantOrders): the group they take and
// the order of its trials and of each trial's stimuli, seeded per participant so order effects
// average out over participants and the same seed gives the same orders.
#include <algorithm>
#include <map>
#include <string>

#include "headmotion/mushra.h"
#include "headmotion/seed.h"

namespace headmotion::mushra {

namespace {

constexpr std::uint64_t kPresentationTag = 0x70726573656E74;  // "present": the orders' streams (seed.h)

template <class T>
void shuffle(std::vector<T>& v, Rng& rng) {  // Fisher-Yates, from the back
    for (std::size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[rng.uniformBelow(i)]);
}

}  // namespace

int participantCount(const DesignOptions& o) { return o.participants > 0 ? o.participants : 4 * o.groups; }

std::vector<ParticipantOrder> participantOrders(const Design& d) {
    const int n = participantCount(d.options);
    // Trials and their stimuli per group, in the design's order.
    std::map<int, std::vector<std::string>> trialsOf;
    std::map<std::string, std::vector<std::string>> stimuliOf;
    for (const Stimulus& s : d.stimuli) {
        std::vector<std::string>& trials = trialsOf[s.group];
        if (std::find(trials.begin(), trials.end(), s.trialId) == trials.end()) trials.push_back(s.trialId);
        stimuliOf[s.trialId].push_back(s.id);
    }
    const int digits = std::max(3, int(std::to_string(n).size()));
    std::vector<ParticipantOrder> out;
    for (int p = 1; p <= n; ++p) {
        ParticipantOrder o;
        o.participant = p;
        o.group = 1 + (p - 1) % d.options.groups;
        std::string number = std::to_string(p);
        number.insert(0, std::size_t(std::max(0, digits - int(number.size()))), '0');
        o.config = "hemvip/" + number + "_g" + std::to_string(o.group) + ".json";
        Rng rng(seedFor(d.options.seed, kPresentationTag), std::uint64_t(p));
        o.trialIds = trialsOf[o.group];
        shuffle(o.trialIds, rng);
        for (const std::string& t : o.trialIds) {
            o.stimulusIds.push_back(stimuliOf[t]);
            shuffle(o.stimulusIds.back(), rng);
        }
        out.push_back(std::move(o));
    }
    return out;
}

}  // namespace headmotion::mushra
