// A JACK client for bench/av_sync.sh: an input port connected to the first output port whose
// name contains argv[1] (the GUI's sound, through PortAudio), printing for each click (a sample
// above 0.3 after at least 0.2 s below it) the monotonic time in microseconds at which JACK will
// have played it (CLOCK_MONOTONIC, as std::chrono::steady_clock): the cycle's first frame, plus the click's offset in the cycle, plus the
// port's playback latency. It also prints each xrun JACK reports ("xrun US", the monotonic time
// it was told): there the sound itself was cut or late, so the script does not judge the clock by
// the clicks right after one. Runs until killed.
//   av_sync_probe CLIENT_SUBSTRING
#include <jack/jack.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>

namespace {

jack_client_t* client = nullptr;
jack_port_t* input = nullptr;
std::atomic<jack_port_t*> source{nullptr};  // the port listened to: its latency to the speakers
std::atomic<bool> stop{false};
std::atomic<long long> clickUs{-1};
std::atomic<int> xruns{0};
long quietFrames = 1 << 30;

int process(jack_nframes_t frames, void*) {
    const auto* x = static_cast<const float*>(jack_port_get_buffer(input, frames));
    jack_latency_range_t latency{0, 0};
    if (jack_port_t* s = source.load()) jack_port_get_latency_range(s, JackPlaybackLatency, &latency);
    const jack_nframes_t start = jack_last_frame_time(client);
    const long minQuiet = long(0.2 * jack_get_sample_rate(client));
    for (jack_nframes_t i = 0; i < frames; ++i) {
        if (std::fabs(x[i]) > 0.3f) {
            if (quietFrames >= minQuiet && clickUs.load() < 0)
                clickUs = (long long)jack_frames_to_time(client, start + i + latency.max);
            quietFrames = 0;
        } else {
            ++quietFrames;
        }
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: av_sync_probe CLIENT_SUBSTRING\n");
        return 2;
    }
    std::signal(SIGTERM, [](int) { stop = true; });
    std::signal(SIGINT, [](int) { stop = true; });
    client = jack_client_open("av_sync_probe", JackNoStartServer, nullptr);
    if (!client) {
        std::fprintf(stderr, "av_sync_probe: no JACK server\n");
        return 1;
    }
    input = jack_port_register(client, "in", JACK_DEFAULT_AUDIO_TYPE, JackPortIsInput, 0);
    jack_set_process_callback(client, process, nullptr);
    jack_set_xrun_callback(client, [](void*) { ++xruns; return 0; }, nullptr);
    jack_activate(client);
    std::printf("probe ready, rate %u, jack time %lld us, monotonic %lld us\n", jack_get_sample_rate(client),
                (long long)jack_get_time(),
                (long long)std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now().time_since_epoch()).count());
    std::fflush(stdout);
    bool connected = false;
    while (!stop) {
        if (!connected) {  // the GUI's stream appears once it opens PortAudio
            if (const char** ports = jack_get_ports(client, argv[1], JACK_DEFAULT_AUDIO_TYPE, JackPortIsOutput)) {
                for (int i = 0; ports[i]; ++i)
                    if (!connected && std::strstr(ports[i], "av_sync_probe") == nullptr &&
                        jack_connect(client, ports[i], jack_port_name(input)) == 0) {
                        source = jack_port_by_name(client, ports[i]);
                        jack_latency_range_t l{0, 0};
                        jack_port_get_latency_range(source.load(), JackPlaybackLatency, &l);
                        std::printf("connected %s, playback latency %u..%u frames\n", ports[i], l.min, l.max);
                        connected = true;
                    }
                jack_free(ports);
                std::fflush(stdout);
            }
        }
        if (const int x = xruns.exchange(0); x > 0) {
            const long long monoNow =
                std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
            for (int i = 0; i < x; ++i) std::printf("xrun %lld\n", monoNow);
            std::fflush(stdout);
        }
        const long long c = clickUs.exchange(-1);
        if (c >= 0) {
            // JACK's clock is not CLOCK_MONOTONIC (here 0.2 s apart): carry the time over by
            // reading both now.
            const long long jackNow = (long long)jack_get_time();
            const long long monoNow =
                std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
            std::printf("click %lld\n", monoNow - (jackNow - c));
            std::fflush(stdout);
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    jack_client_close(client);
    return 0;
}
