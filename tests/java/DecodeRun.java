// Subscribes to every channel of a live EVOLVE run with Debian's lcm.jar and the project's
// types jar, decodes each message with the Java class its channel carries, and prints per
// channel how many were seen and decoded: proof that the Java types match the C++ ones on
// the wire (what lcm-spy relies on).
//   java -cp lcm.jar:evolve_lcmtypes.jar:DIR DecodeRun URL RUN_ID SECONDS  (stops early at the run's end)
import java.io.IOException;
import java.util.Map;
import java.util.TreeMap;
import lcm.lcm.LCM;
import lcm.lcm.LCMDataInputStream;
import lcm.lcm.LCMSubscriber;

public class DecodeRun implements LCMSubscriber {
  private final String prefix;
  private final Map<String, int[]> counts = new TreeMap<>();  // channel -> {seen, decoded}

  DecodeRun(String run) { prefix = "EVOLVE_" + run.toUpperCase() + "_"; }

  private volatile long doneAt = 0;  // when the run announced its end

  private void decode(String noun, LCMDataInputStream ins) throws IOException {
    switch (noun) {
      case "JOB": new evolve.job_t(ins); break;
      case "ACK": new evolve.ack_t(ins); break;
      case "ROLLOUT": case "WEIGHTS": new evolve.chunk_t(ins); break;
      case "RESEND": new evolve.resend_t(ins); break;
      case "STATUS": new evolve.learner_status_t(ins); break;
      case "STAGE":
        if (new evolve.stage_t(ins).done && doneAt == 0) doneAt = System.currentTimeMillis();
        break;
      case "HEARTBEAT": new evolve.heartbeat_t(ins); break;
      case "CRITIC_REQ": new evolve.critic_request_t(ins); break;
      case "CRITIC_REP": new evolve.critic_reply_t(ins); break;
      default: throw new IOException("no type for channel noun " + noun);
    }
  }

  public synchronized void messageReceived(LCM lcm, String channel, LCMDataInputStream ins) {
    if (!channel.startsWith(prefix)) return;
    int[] c = counts.computeIfAbsent(channel, k -> new int[2]);
    c[0]++;
    try {
      decode(channel.substring(prefix.length()), ins);
      c[1]++;
    } catch (IOException e) {
      System.err.println(channel + ": " + e.getMessage());
    }
  }

  public static void main(String[] args) throws Exception {
    LCM lcm = new LCM(args[0]);
    DecodeRun d = new DecodeRun(args[1]);
    lcm.subscribe("EVOLVE_" + args[1].toUpperCase() + "_.*", d);
    System.out.println("subscribed");  // the readiness line the test waits for
    System.out.flush();
    // Until the run has ended (and a second more for its last messages), or SECONDS.
    final long end = System.currentTimeMillis() + (long) (Double.parseDouble(args[2]) * 1000);
    while (System.currentTimeMillis() < end && (d.doneAt == 0 || System.currentTimeMillis() < d.doneAt + 1000))
      Thread.sleep(100);
    synchronized (d) {
      for (Map.Entry<String, int[]> e : d.counts.entrySet())
        System.out.println(e.getKey() + " " + e.getValue()[0] + " " + e.getValue()[1]);
    }
    System.exit(0);
  }
}
